find_package(GTest REQUIRED)
include(octrace_kernel_checks)
include(GoogleTest)

# One executable per tests/test_*.cpp. Tests find the real models in ../shared/models relative to
# the source root and skip with the reason when that folder is absent.
file(GLOB OCTRACE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_library(octrace_test_support STATIC support/test_support.cpp)
target_include_directories(octrace_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(octrace_test_support PUBLIC octrace_scenes GTest::gtest)
target_compile_definitions(octrace_test_support PUBLIC
  OCTRACE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  OCTRACE_BINARY_DIR="${PROJECT_BINARY_DIR}")
foreach(src ${OCTRACE_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  # Backend-specific tests use their backend's internals, so they exist only when it is built; the
  # conformance and probe tests still cover every backend and skip, with the reason, when one is
  # missing.
  if(name STREQUAL "test_cuda_backend" AND NOT TARGET octrace_backend_cuda)
    message(STATUS "octrace: CUDA backend not built, so test_cuda_backend is not built")
    continue()
  endif()
  if(name STREQUAL "test_opencl_backend" AND NOT TARGET octrace_backend_opencl)
    message(STATUS "octrace: OpenCL backend not built, so test_opencl_backend is not built")
    continue()
  endif()
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE octrace_test_support GTest::gtest_main)
  # Only tests that run kernels link the backends, so loader and octree tests build on their own.
  if(name MATCHES "^test_(accuracy|backend|conformance|cli|probe|opencl|cuda|tbb|trace|variants)")
    target_link_libraries(${name} PRIVATE octrace_backends)
  endif()
  if(name STREQUAL "test_octree_build_parallel")
    target_link_libraries(${name} PRIVATE TBB::tbb)
  endif()
  if(name STREQUAL "test_device_choice")
    target_link_libraries(${name} PRIVATE octrace_backend_common)
  endif()
  if(name MATCHES "^test_cli")
    add_dependencies(${name} octrace)
  endif()
  # The tests run kernel functions on the host (octrace/host_kernel.h), so they take the kernel's
  # flags: contraction off, or on in the OCTRACE_KERNEL_CONTRACT check.
  target_compile_options(${name} PRIVATE ${OCTRACE_KERNEL_FP_FLAGS})
  # Only the CLI tests run the octrace binary; naming it for the others would make every test
  # depend on the whole CLI (minutes of the contraction step's build, cmake/test.sh).
  if(name MATCHES "^test_cli")
    gtest_discover_tests(${name} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60
                         NO_PRETTY_VALUES PROPERTIES ENVIRONMENT "OCTRACE_EXE=$<TARGET_FILE:octrace>")
  else()
    gtest_discover_tests(${name} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60
                         NO_PRETTY_VALUES)
  endif()
endforeach()

# Formatting is part of the suite: every tracked C, C++, CUDA and OpenCL source must be unchanged
# by clang-format 14 (cmake/check_format.sh lists the files that are not). Without clang-format
# the test fails and says so. `ctest -LE format` leaves it out while working.
add_test(NAME clang_format COMMAND bash ${PROJECT_SOURCE_DIR}/cmake/check_format.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(clang_format PROPERTIES LABELS format)
