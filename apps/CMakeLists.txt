# The commands as a library, so that the fuzz harness of the command-line parser
# (tests/fuzz/fuzz_cli.cpp) parses with exactly the app the tool builds.
add_subdirectory(viewer)
include(distributed/mpi.cmake)
add_library(octrace_cli STATIC cli_common.cpp cmd_render.cpp cmd_info.cpp cmd_trace.cpp cmd_check.cpp output_files.cpp
  viewer/cmd_view.cpp viewer/orbit_camera.cpp viewer/view_session.cpp
  distributed/band_scheduler.cpp distributed/job_local.cpp distributed/render_distributed.cpp)
target_include_directories(octrace_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/viewer ${CMAKE_CURRENT_SOURCE_DIR}/distributed)
target_link_libraries(octrace_cli PUBLIC octrace_lib octrace_scenes octrace_backends CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt TBB::tbb glm::glm)
target_compile_definitions(octrace_cli PRIVATE OCTRACE_VERSION="${PROJECT_VERSION}" OCTRACE_HAVE_VIEWER_WINDOW=${OCTRACE_HAVE_VIEWER_WINDOW})
if(OCTRACE_HAVE_VIEWER_WINDOW)
  target_link_libraries(octrace_cli PUBLIC octrace_view_window)
endif()
if(OCTRACE_HAVE_MPI)
  target_sources(octrace_cli PRIVATE distributed/job_mpi.cpp)
  target_compile_definitions(octrace_cli PRIVATE OCTRACE_HAVE_MPI=1)
  target_link_libraries(octrace_cli PUBLIC MPI::MPI_CXX)
endif()
target_compile_options(octrace_cli PRIVATE ${OCTRACE_HOST_FP_FLAGS} -Wall -Wextra)

add_executable(octrace octrace_main.cpp)
target_link_libraries(octrace PRIVATE octrace_cli)
target_compile_options(octrace PRIVATE ${OCTRACE_HOST_FP_FLAGS} -Wall -Wextra)
