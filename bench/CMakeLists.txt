# Benchmarks (bench/README.md). They validate against the reference before timing.
add_executable(bench_frames bench_frames.cpp)
target_link_libraries(bench_frames PRIVATE octrace_scenes octrace_backends CLI11::CLI11 fmt::fmt TBB::tbb)
target_compile_options(bench_frames PRIVATE ${OCTRACE_HOST_FP_FLAGS} -Wall -Wextra)
add_executable(bench_effects bench_effects.cpp)
target_link_libraries(bench_effects PRIVATE octrace_scenes octrace_backends CLI11::CLI11 fmt::fmt TBB::tbb)
target_compile_options(bench_effects PRIVATE ${OCTRACE_HOST_FP_FLAGS} -Wall -Wextra)
add_executable(bench_octree_build bench_octree_build.cpp)
target_link_libraries(bench_octree_build PRIVATE octrace_scenes CLI11::CLI11 fmt::fmt TBB::tbb)
target_compile_options(bench_octree_build PRIVATE ${OCTRACE_HOST_FP_FLAGS} -Wall -Wextra)
# The benchmark in miniature, run by the test suite so that it cannot rot: validation against the
# reference included, timings not judged.
if(OCTRACE_BUILD_TESTS)
  add_test(NAME bench_frames_quick COMMAND bench_frames --quick --backends tbb,opencl)
  set_tests_properties(bench_frames_quick PROPERTIES LABELS bench TIMEOUT 300)
endif()
