#!/usr/bin/env bash
# README command 2 (and .ci/run): install what is missing, build, run the whole CTest suite.
set -euo pipefail
cd "$(dirname "$0")/.."
./cmake/install_deps.sh
cmake --preset ci
cmake --build --preset ci
ctest --preset ci
