#!/usr/bin/env bash
# Installs what is needed (scripts/setup.sh), then runs the main job: the simulated corridor demo.
# Extra arguments go to `wheelchair-vs demo` (e.g. --out DIR).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup.sh
exec .venv/bin/wheelchair-vs demo "$@"
