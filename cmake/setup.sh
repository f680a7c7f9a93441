#!/usr/bin/env bash
# README command 1: install what is missing, build Release, render the built-in default scene.
set -euo pipefail
cd "$(dirname "$0")/.."
./cmake/install_deps.sh
cmake --preset release
cmake --build --preset release
./build/release/apps/octrace render builtin:default -o octrace.png
echo "setup: wrote $(pwd)/octrace.png"
