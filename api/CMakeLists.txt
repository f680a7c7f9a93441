# The library API (core/include/octrace/octrace.h): what an installed consumer links as
# octrace::octrace, and what the command line tool runs through. The internal libraries are
# linked privately: a consumer compiles against octrace.h and error.h alone, and links the static
# archives (and their dependencies, which octraceConfig.cmake finds) without seeing their headers.
add_library(octrace_lib STATIC octrace.cpp)
set_target_properties(octrace_lib PROPERTIES EXPORT_NAME octrace OUTPUT_NAME octrace)
add_library(octrace::octrace ALIAS octrace_lib)
target_include_directories(octrace_lib
  PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/core/include>
         $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
         $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(octrace_lib PUBLIC cxx_std_17)
target_link_libraries(octrace_lib PRIVATE octrace_scenes octrace_backends nlohmann_json::nlohmann_json
                                          fmt::fmt)
target_compile_definitions(octrace_lib PRIVATE OCTRACE_VERSION="${PROJECT_VERSION}")
target_compile_options(octrace_lib PRIVATE ${OCTRACE_HOST_FP_FLAGS} -Wall -Wextra)
