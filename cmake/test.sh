#!/usr/bin/env bash
# README command 2 (and .ci/run): install what is missing, build, run the whole CTest suite, the
# hard cases again with FP contraction on (docs/accuracy.md), then the fuzz harnesses and the
# whole suite again under the sanitizers (docs/reliability.md).
set -euo pipefail
cd "$(dirname "$0")/.."
started=$SECONDS
took() { echo "test.sh: $1 took $(((SECONDS - $2) / 60)) min $(((SECONDS - $2) % 60)) s"; }
./cmake/install_deps.sh
t=$SECONDS
cmake --preset ci
cmake --build --preset ci
ctest --preset ci
took "the main build and suite" "$t"
# The contraction-invariance check (numerics.md case 3, docs/accuracy.md): the hard-case tests
# only, against a kernel built with FP contraction on (TBB -ffp-contract=fast -mfma, OpenCL
# FP_CONTRACT ON), in build/contract. -mfma needs a CPU with FMA.
if grep -qw fma /proc/cpuinfo 2>/dev/null; then
  t=$SECONDS
  cmake --preset contract
  cmake --build --preset contract
  ctest --preset contract
  took "the contraction step" "$t"
else
  echo "test.sh: this CPU has no FMA, so the contraction step (-mfma) is not run"
fi
# The fuzz harnesses (docs/reliability.md): about a minute of fuzzing, after the suite.
t=$SECONDS
if command -v clang++-14 >/dev/null; then
  cmake --preset fuzz
  cmake --build --preset fuzz
  ctest --preset fuzz
  took "the fuzz step" "$t"
else
  echo "test.sh: clang++-14 not found, so the fuzz harnesses are not run"
fi
# The sanitizer build (docs/reliability.md, "Sanitizers"). OCTRACE_TEST_SANITIZE=0 leaves it out
# of a local run, saying so; CI runs it.
if [ "${OCTRACE_TEST_SANITIZE:-1}" = 0 ]; then
  echo "test.sh: OCTRACE_TEST_SANITIZE=0, so the sanitizer build is not run"
else
  t=$SECONDS
  echo "test.sh: sanitizer step: the whole suite with ASan + UBSan (-O1) on TBB and OpenCL (PoCL);" \
    "CUDA is not built in it, since nvcc's device code cannot be sanitized"
  echo "test.sh: LeakSanitizer ignores leaks inside PoCL and LLVM (cmake/lsan_suppressions.txt):" \
    "PoCL 3.1 leaks a few MiB on its own worker threads per kernel compile; octrace's own" \
    "allocations and every ASan and UBSan error stay checked"
  cmake --preset sanitize
  cmake --build --preset sanitize
  ctest --preset sanitize
  took "the sanitizer step" "$t"
fi
took "test.sh" "$started"
