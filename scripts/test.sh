#!/usr/bin/env bash
# Runs every test: the C++ GoogleTest suite and the CMake consumer projects (ctest), then the
# Python suite (pytest) against the installed package. Run scripts/setup.sh first (make test does).
set -euo pipefail
cd "$(dirname "$0")/.."
VENV_PY=.venv/bin/python
# cmake and ninja come from the venv (scripts/setup.sh installs them there).
export PATH="$PWD/.venv/bin:$PATH"
BUILD=build/tests
cmake -S . -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=Release -DPEDTRACK_BUILD_TESTS=ON \
  -DPEDTRACK_BUILD_APPS=ON
cmake --build "$BUILD"
(cd "$BUILD" && ctest --output-on-failure --no-tests=error)
# tests/python/test_executable.py runs this build's pedtrack-mot (built when CLI11 is installed).
if [ -x "$BUILD/pedtrack-mot" ]; then
  export PEDTRACK_MOT_EXE="$PWD/$BUILD/pedtrack-mot"
fi
# Run pytest from outside the source tree's python/ folder so the installed package is tested.
"$VENV_PY" -m pytest -p no:cacheprovider tests/python "$@"
