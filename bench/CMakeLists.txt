# Benchmarks (bench/README.md). They validate against the reference before timing.
add_executable(bench_frames bench_frames.cpp)
target_link_libraries(bench_frames PRIVATE octrace_scenes octrace_backends CLI11::CLI11 fmt::fmt TBB::tbb)
target_compile_options(bench_frames PRIVATE ${OCTRACE_HOST_FP_FLAGS} -Wall -Wextra)
add_executable(bench_effects bench_effects.cpp)
target_link_libraries(bench_effects PRIVATE octrace_scenes octrace_backends CLI11::CLI11 fmt::fmt TBB::tbb)
target_compile_options(bench_effects PRIVATE ${OCTRACE_HOST_FP_FLAGS} -Wall -Wextra)
add_executable(bench_accuracy bench_accuracy.cpp)
target_link_libraries(bench_accuracy PRIVATE octrace_scenes octrace_backends CLI11::CLI11 fmt::fmt TBB::tbb)
target_compile_options(bench_accuracy PRIVATE ${OCTRACE_HOST_FP_FLAGS} -Wall -Wextra)
add_executable(bench_octree_build bench_octree_build.cpp)
target_link_libraries(bench_octree_build PRIVATE octrace_scenes CLI11::CLI11 fmt::fmt TBB::tbb)
target_compile_options(bench_octree_build PRIVATE ${OCTRACE_HOST_FP_FLAGS} -Wall -Wextra)
# A sanitizer build (docs/reliability.md) builds by default only the benchmarks the suite runs
# (bench_frames here, bench_peer below, through their --quick tests); the others stay targets.
if(OCTRACE_SANITIZE)
  set_target_properties(bench_effects bench_octree_build PROPERTIES EXCLUDE_FROM_ALL ON)
endif()
# The benchmark in miniature, run by the test suite so that it cannot rot: validation against the
# reference included, timings not judged.
if(OCTRACE_BUILD_TESTS)
  add_test(NAME bench_frames_quick COMMAND bench_frames --quick --backends tbb,opencl)
  set_tests_properties(bench_frames_quick PROPERTIES LABELS bench TIMEOUT 300)
  add_test(NAME bench_accuracy_quick COMMAND bench_accuracy --quick --backends tbb,opencl)
  set_tests_properties(bench_accuracy_quick PROPERTIES LABELS bench TIMEOUT 300)
endif()

# The Embree 3 peer (bench_peer, bench/README.md) is optional: it is built when Embree 3's CMake
# package is found (Debian: libembree-dev), and everything else builds without it.
find_package(embree 3 CONFIG QUIET)
if(embree_FOUND)
  message(STATUS "octrace: Embree ${embree_VERSION} found, building the Embree peer benchmark bench_peer")
  add_executable(bench_peer bench_peer.cpp embree_peer.cpp)
  target_link_libraries(bench_peer PRIVATE octrace_scenes octrace_backends CLI11::CLI11 fmt::fmt TBB::tbb embree)
  target_compile_options(bench_peer PRIVATE ${OCTRACE_HOST_FP_FLAGS} -Wall -Wextra)
  target_compile_definitions(bench_peer PRIVATE OCTRACE_SHARED_MODELS="${PROJECT_SOURCE_DIR}/../shared/models")
  if(OCTRACE_BUILD_TESTS)
    # A few seconds on built-in scenes; fails when octrace and Embree disagree (validation).
    add_test(NAME bench_peer_quick COMMAND bench_peer --quick --embree-robust)
    set_tests_properties(bench_peer_quick PROPERTIES LABELS bench TIMEOUT 120)
  endif()
elseif(CMAKE_DISABLE_FIND_PACKAGE_embree)
  message(STATUS "octrace: Embree peer benchmark bench_peer not built: CMAKE_DISABLE_FIND_PACKAGE_embree is set")
elseif(embree_CONSIDERED_VERSIONS)
  set(_embree_versions ${embree_CONSIDERED_VERSIONS})
  list(REMOVE_DUPLICATES _embree_versions)
  list(JOIN _embree_versions ", " _embree_versions)
  message(STATUS "octrace: Embree peer benchmark bench_peer not built: found Embree ${_embree_versions}, "
                 "which is not version 3 (bench_peer uses the Embree 3 API)")
else()
  message(STATUS "octrace: Embree peer benchmark bench_peer not built: no Embree 3 CMake package found "
                 "(install libembree-dev, or set embree_DIR to the folder of embree-config.cmake)")
endif()
