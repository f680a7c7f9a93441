# OpenCL backend. OCTRACE_WITH_OPENCL=AUTO builds it when an OpenCL library and headers are found
# and skips it otherwise; ON makes a missing OpenCL an error.
find_package(OpenCL QUIET)
if(NOT OpenCL_FOUND)
  if(OCTRACE_WITH_OPENCL STREQUAL "ON")
    message(FATAL_ERROR "OCTRACE_WITH_OPENCL=ON but no OpenCL library and headers were found "
                        "(Debian: ocl-icd-opencl-dev opencl-headers; a driver such as pocl-opencl-icd)")
  endif()
  message(STATUS "OpenCL not found: the OpenCL backend is not built")
  return()
endif()
message(STATUS "OpenCL backend: ${OpenCL_LIBRARIES} (headers ${OpenCL_INCLUDE_DIRS})")

# The program source is entry.cl with every #include inlined, embedded at build time; the step
# reruns when the entry file, any shared kernel header or any file here changes.
include(embed_kernel_source)
file(GLOB OCTRACE_OPENCL_KERNEL_DEPS CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/core/kernel/*.h
     ${CMAKE_CURRENT_SOURCE_DIR}/kernel/*)
set(OCTRACE_OPENCL_GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/generated)
octrace_embed_kernel_source(
  ENTRY ${CMAKE_CURRENT_SOURCE_DIR}/kernel/entry.cl
  OUTPUT ${OCTRACE_OPENCL_GEN_DIR}/opencl_kernel_source.h
  FLAT ${OCTRACE_OPENCL_GEN_DIR}/octrace_kernel_flat.cl
  DEPENDS ${OCTRACE_OPENCL_KERNEL_DEPS})

add_library(octrace_backend_opencl STATIC
  kernel_source.cpp
  opencl_backend.cpp
  opencl_devices.cpp
  opencl_errors.cpp
  opencl_launch.cpp
  opencl_program.cpp
  ${OCTRACE_OPENCL_GEN_DIR}/opencl_kernel_source.h)
target_include_directories(octrace_backend_opencl
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
  PRIVATE ${OCTRACE_OPENCL_GEN_DIR})
target_compile_definitions(octrace_backend_opencl PUBLIC CL_TARGET_OPENCL_VERSION=120)
target_link_libraries(octrace_backend_opencl PUBLIC octrace_core OpenCL::OpenCL
  PRIVATE octrace_backend_common)
target_compile_options(octrace_backend_opencl PRIVATE ${OCTRACE_HOST_FP_FLAGS} -Wall -Wextra)
