# Host code that more than one backend needs and that no backend owns: the --device choice and the
# test hook OCTRACE_TEST_FAULT. Its headers are included as "common/<name>.h", so a reader sees
# where they live.
add_library(octrace_backend_common STATIC device_choice.cpp test_fault.cpp)
target_include_directories(octrace_backend_common PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/..>)
target_link_libraries(octrace_backend_common PUBLIC octrace_core)
target_compile_options(octrace_backend_common PRIVATE ${OCTRACE_HOST_FP_FLAGS} -Wall -Wextra)
