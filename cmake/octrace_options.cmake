# Build options. Each backend is an option; OpenCL and CUDA default to "build when found".
option(OCTRACE_WITH_TBB "Build the TBB backend (the reference backend, always needed)" ON)
set(OCTRACE_WITH_OPENCL "AUTO" CACHE STRING "Build the OpenCL backend: ON, OFF or AUTO (when found)")
set(OCTRACE_WITH_CUDA "AUTO" CACHE STRING "Build the CUDA backend: ON, OFF or AUTO (when nvcc is found)")
set(OCTRACE_WITH_PYTHON "AUTO" CACHE STRING "Build the Python module: ON, OFF or AUTO (when pybind11, NumPy and the Python headers are found)")
set(OCTRACE_WITH_MPI "AUTO" CACHE STRING "Build MPI rendering (octrace render under mpirun): ON, OFF or AUTO (when Open MPI is found)")
option(OCTRACE_BUILD_TESTS "Build the test suite" ON)
option(OCTRACE_BUILD_BENCH "Build the benchmarks" ON)
option(OCTRACE_FUZZ "Build the libFuzzer harnesses of tests/fuzz (needs clang with libFuzzer)" OFF)
option(OCTRACE_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)

if(NOT OCTRACE_WITH_TBB)
  message(FATAL_ERROR "OCTRACE_WITH_TBB=OFF: the TBB backend is the reference backend and cannot be disabled")
endif()

# Cross-checks between backends depend on identical float rounding: no fast-math anywhere, and no
# contraction of a*b+c into fused multiply-adds (DESIGN.md section 5; docs/decisions.md).
set(OCTRACE_HOST_FP_FLAGS -ffp-contract=off -fno-fast-math)

# The contraction-invariance check (numerics.md case 3; docs/accuracy.md, "FP contraction"): the
# kernel built the way a compiler that fuses multiply-adds would build it, so that the hard cases
# can be run against it. ON compiles the TBB kernel variants and the tests (which run the kernel's
# functions on the host) with -ffp-contract=fast -mfma (x86-64 needs -mfma before GCC emits any
# fused multiply-add; the CPU must have FMA), and makes the OpenCL backend build its programs with
# FP_CONTRACT ON and -cl-mad-enable (OCTRACE_OPENCL_CONTRACT=0/1 overrides that at run time).
# CUDA's default --fmad=true is the analogue there; it cannot run here. Never for a release build:
# cross-backend bitwise checks assume contraction off.
option(OCTRACE_KERNEL_CONTRACT "Build the kernel with FP contraction on (the case-3 check only)" OFF)
# The kernel also takes -fno-trapping-math: no octrace code reads or traps on the IEEE exception
# flags, and without it GCC refuses to if-convert (and so to vectorize) a loop whose float
# operations it has sunk into a branch, as several of the packet traversal's per-lane loops
# (core/kernel/octree/traverse_packet.h; measured: TBB packet trace 1.13x to 1.38x slower without
# it on the bunny, the teapot and a 16k cloud, ray-by-ray trace unchanged, docs/decisions.md). It
# changes no result: every operation still rounds as IEEE 754 says, NaN and signed zeros included.
if(OCTRACE_KERNEL_CONTRACT)
  set(OCTRACE_KERNEL_FP_FLAGS -ffp-contract=fast -mfma -fno-fast-math -fno-trapping-math)
else()
  set(OCTRACE_KERNEL_FP_FLAGS ${OCTRACE_HOST_FP_FLAGS} -fno-trapping-math)
endif()

if(OCTRACE_SANITIZE)
  # Host C and C++ only: nvcc does not take these flags, and device code has no sanitizer here.
  # float-cast-overflow (a float outside the range of the integer it is converted to) is undefined
  # behaviour that -fsanitize=undefined leaves out in GCC; float division by zero is not checked,
  # because the kernel relies on IEEE infinities (reciprocal directions). No recovery, so that a
  # report fails its test.
  set(OCTRACE_SANITIZE_FLAGS -fsanitize=address,undefined,float-cast-overflow)
  add_compile_options($<$<COMPILE_LANGUAGE:C,CXX>:${OCTRACE_SANITIZE_FLAGS}>
                      $<$<COMPILE_LANGUAGE:C,CXX>:-fno-sanitize-recover=all>
                      $<$<COMPILE_LANGUAGE:C,CXX>:-fno-omit-frame-pointer>)
  add_link_options($<$<LINK_LANGUAGE:C,CXX>:${OCTRACE_SANITIZE_FLAGS}>)
endif()
