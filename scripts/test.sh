#!/usr/bin/env bash
# Installs what is needed (scripts/setup.sh), then runs every test: C++ (ctest) and Python (pytest).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup.sh
echo "[test] ctest"
ctest --test-dir build/py --output-on-failure -j2
echo "[test] pytest"
# Run from outside the source tree so the tests see the installed package, not python/.
cd tests && ../.venv/bin/python -m pytest -q -p no:cacheprovider --rootdir=. .
