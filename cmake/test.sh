#!/usr/bin/env bash
# README command 2 (and .ci/run): install what is missing, build, run the whole CTest suite.
set -euo pipefail
cd "$(dirname "$0")/.."
./cmake/install_deps.sh
cmake --preset ci
cmake --build --preset ci
ctest --preset ci
# The fuzz harnesses (docs/reliability.md): about a minute of fuzzing, after the suite.
if command -v clang++-14 >/dev/null; then
  cmake --preset fuzz
  cmake --build --preset fuzz
  ctest --preset fuzz
else
  echo "test.sh: clang++-14 not found, so the fuzz harnesses are not run"
fi
