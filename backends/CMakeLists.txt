# Each backend builds a static library octrace_backend_<name> and defines OCTRACE_HAVE_<NAME> on
# the registry, the one place that creates backends by name.
add_library(octrace_backends STATIC registry.cpp)
target_link_libraries(octrace_backends PUBLIC octrace_core)

add_subdirectory(common)
add_subdirectory(tbb)
target_link_libraries(octrace_backends PUBLIC octrace_backend_tbb)
target_compile_definitions(octrace_backends PRIVATE OCTRACE_HAVE_TBB=1)

if(NOT OCTRACE_WITH_OPENCL STREQUAL "OFF")
  add_subdirectory(opencl)
endif()
if(TARGET octrace_backend_opencl)
  target_link_libraries(octrace_backends PUBLIC octrace_backend_opencl)
  target_compile_definitions(octrace_backends PRIVATE OCTRACE_HAVE_OPENCL=1)
endif()

if(NOT OCTRACE_WITH_CUDA STREQUAL "OFF")
  add_subdirectory(cuda)
endif()
if(TARGET octrace_backend_cuda)
  target_link_libraries(octrace_backends PUBLIC octrace_backend_cuda)
  target_compile_definitions(octrace_backends PRIVATE OCTRACE_HAVE_CUDA=1)
endif()
