add_executable(octrace octrace_main.cpp cli_common.cpp cmd_render.cpp cmd_info.cpp cmd_trace.cpp cmd_check.cpp)
target_link_libraries(octrace PRIVATE octrace_scenes octrace_backends CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt TBB::tbb)
target_compile_definitions(octrace PRIVATE OCTRACE_VERSION="${PROJECT_VERSION}")
target_compile_options(octrace PRIVATE ${OCTRACE_HOST_FP_FLAGS} -Wall -Wextra)
