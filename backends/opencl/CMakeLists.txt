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

# The flattener (kernel_source.cpp) serves twice: in octrace_embed_kernel, the host tool that
# embeds the program at build time, and in the backend, for OCTRACE_KERNEL_SOURCE_DIR at run time.
# It needs only the header-only octrace/error.h from core, not the core library, so the tool is
# ready before core is built.
add_library(octrace_kernel_source STATIC kernel_source.cpp)
target_include_directories(octrace_kernel_source
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}> $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/core/include>)
target_link_libraries(octrace_kernel_source PUBLIC fmt::fmt)
target_compile_options(octrace_kernel_source PRIVATE -Wall -Wextra)
add_executable(octrace_embed_kernel embed_kernel_main.cpp)
target_link_libraries(octrace_embed_kernel PRIVATE octrace_kernel_source)

# The program source is entry.cl with every #include inlined, embedded at build time; the step
# reruns when the entry file, any shared kernel header (in any subfolder of core/kernel) or any
# file here changes.
include(embed_kernel_source)
file(GLOB_RECURSE OCTRACE_OPENCL_KERNEL_DEPS CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/core/kernel/*.h
     ${CMAKE_CURRENT_SOURCE_DIR}/kernel/*)
set(OCTRACE_OPENCL_GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/generated)
octrace_embed_kernel_source(
  ENTRY ${CMAKE_CURRENT_SOURCE_DIR}/kernel/entry.cl
  OUTPUT ${OCTRACE_OPENCL_GEN_DIR}/opencl_kernel_source.h
  FLAT ${OCTRACE_OPENCL_GEN_DIR}/octrace_kernel_flat.cl
  DEPENDS ${OCTRACE_OPENCL_KERNEL_DEPS})

add_library(octrace_backend_opencl STATIC
  opencl_backend.cpp
  opencl_devices.cpp
  opencl_errors.cpp
  opencl_launch.cpp
  opencl_program.cpp
  ${OCTRACE_OPENCL_GEN_DIR}/opencl_kernel_source.h)
target_include_directories(octrace_backend_opencl
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
  PRIVATE ${OCTRACE_OPENCL_GEN_DIR})
target_compile_definitions(octrace_backend_opencl PUBLIC CL_TARGET_OPENCL_VERSION=120)
target_link_libraries(octrace_backend_opencl PUBLIC octrace_core octrace_kernel_source OpenCL::OpenCL
  PRIVATE octrace_backend_common)
target_compile_options(octrace_backend_opencl PRIVATE ${OCTRACE_HOST_FP_FLAGS} -Wall -Wextra)
# FP contraction in the OpenCL programs only for the OCTRACE_KERNEL_CONTRACT check.
if(OCTRACE_KERNEL_CONTRACT)
  set_source_files_properties(opencl_program.cpp PROPERTIES COMPILE_DEFINITIONS
                              OCTRACE_OPENCL_CONTRACT_DEFAULT=1)
endif()
