#!/usr/bin/env bash
# Installs what is needed (scripts/setup.sh), then runs every test: C++ (ctest) and Python (pytest).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup.sh
echo "[test] ctest"
ctest --test-dir build/py --output-on-failure -j2
echo "[test] ctest under AddressSanitizer + UndefinedBehaviorSanitizer"
cmake -S . -B build/asan -GNinja -DWVS_SANITIZE=ON -DWVS_BUILD_PYTHON=OFF -DWVS_BUILD_TESTS=ON \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build build/asan -j2 >/dev/null
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 LSAN_OPTIONS="suppressions=$PWD/scripts/lsan.supp" \
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 ctest --test-dir build/asan --output-on-failure -j2
echo "[test] pytest"
# Run from outside the source tree so the tests see the installed package, not python/.
cd tests && ../.venv/bin/python -m pytest -q -p no:cacheprovider --rootdir=. .
