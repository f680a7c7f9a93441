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
  if(name MATCHES "^test_opencl_" AND NOT TARGET octrace_backend_opencl)
    message(STATUS "octrace: OpenCL backend not built, so the test_opencl_* tests are not built")
    continue()
  endif()
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE octrace_test_support GTest::gtest_main)
  # Only tests that run kernels link the backends, so loader and octree tests build on their own.
  if(name MATCHES "^test_(accuracy|backend|conformance|cli|probe|opencl|cuda|tbb|trace|variants)")
    target_link_libraries(${name} PRIVATE octrace_backends)
  endif()
  if(name MATCHES "^test_viewer")
    target_link_libraries(${name} PRIVATE octrace_cli)
  endif()
  if(name STREQUAL "test_octree_build_parallel" OR name STREQUAL "test_sparse_fused")
    target_link_libraries(${name} PRIVATE TBB::tbb)
  endif()
  if(name STREQUAL "test_api")
    target_link_libraries(${name} PRIVATE octrace_lib octrace_backends nlohmann_json::nlohmann_json)
  endif()
  if(name STREQUAL "test_cli_distributed" AND OCTRACE_HAVE_MPI)
    target_compile_definitions(${name} PRIVATE OCTRACE_HAVE_MPI=1 OCTRACE_MPIEXEC="${OCTRACE_MPIEXEC}")
  endif()
  if(name STREQUAL "test_cli_distributed")
    target_link_libraries(${name} PRIVATE nlohmann_json::nlohmann_json)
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

# The installed package as an out-of-tree consumer uses it (docs/library.md): cmake --install into
# a temporary prefix, then the examples/ projects configured, built and run against it.
set(_octrace_consumer_flags "")
if(OCTRACE_SANITIZE)
  # The installed archives are instrumented; the consumer must link the same runtime.
  string(REPLACE ";" " " _octrace_consumer_flags "${OCTRACE_SANITIZE_FLAGS}")
endif()
add_test(NAME library_install_examples
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/library_install -DGENERATOR=${CMAKE_GENERATOR}
                 -DLAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER} "-DEXTRA_FLAGS=${_octrace_consumer_flags}"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/library/install_consumer.cmake)
set_tests_properties(library_install_examples PROPERTIES LABELS library TIMEOUT 300)

# The Python module against the tool (tests/python/test_octrace_module.py), when it is built. An
# instrumented module cannot be loaded by an uninstrumented interpreter, so the sanitizer build
# leaves it out.
if(TARGET octrace_python AND NOT OCTRACE_SANITIZE)
  add_test(NAME python_module
           COMMAND ${OCTRACE_PYTHON_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/python/test_octrace_module.py)
  set_tests_properties(python_module PROPERTIES LABELS library TIMEOUT 300
    ENVIRONMENT "PYTHONPATH=${OCTRACE_PYTHON_MODULE_DIR};OCTRACE_EXE=$<TARGET_FILE:octrace>")
elseif(TARGET octrace_python)
  message(STATUS "octrace: sanitizer build, so the python_module test is not run")
endif()

# The API reference builds without a warning: every public member of octrace.h and error.h is
# documented (cmake/octrace_docs.cmake). Doxygen runs on the target's own Doxyfile.
if(TARGET octrace_docs)
  add_test(NAME api_reference
           COMMAND sh -c "mkdir -p docs/api && '${DOXYGEN_EXECUTABLE}' Doxyfile.octrace_docs"
           WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
  set_tests_properties(api_reference PROPERTIES LABELS library TIMEOUT 120)
endif()
