# `cmake --install`: the public API headers (octrace/octrace.h, octrace/error.h), the static
# libraries behind octrace::octrace, the octrace tool, and the CMake package octraceConfig.cmake
# with its version file and exported targets (docs/library.md). The package finds the libraries'
# own dependencies again (find_dependency), with OpenCL and CUDA only where they were built.
include(CMakePackageConfigHelpers)

set(OCTRACE_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/octrace CACHE STRING
    "Where cmake --install puts octraceConfig.cmake, relative to the prefix")

set(_octrace_export_targets octrace_lib octrace_scenes octrace_core octrace_backends
                            octrace_backend_tbb octrace_backend_common)
set(OCTRACE_PACKAGE_BACKENDS tbb)
set(OCTRACE_PACKAGE_OPENCL OFF)
set(OCTRACE_PACKAGE_CUDA OFF)
if(TARGET octrace_backend_opencl)
  list(APPEND _octrace_export_targets octrace_backend_opencl octrace_kernel_source)
  list(APPEND OCTRACE_PACKAGE_BACKENDS opencl)
  set(OCTRACE_PACKAGE_OPENCL ON)
endif()
if(TARGET octrace_backend_cuda)
  list(APPEND _octrace_export_targets octrace_backend_cuda)
  list(APPEND OCTRACE_PACKAGE_BACKENDS cuda)
  set(OCTRACE_PACKAGE_CUDA ON)
endif()

install(TARGETS ${_octrace_export_targets} EXPORT octraceTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS octrace RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${PROJECT_SOURCE_DIR}/core/include/octrace/octrace.h
              ${PROJECT_SOURCE_DIR}/core/include/octrace/error.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/octrace)
install(EXPORT octraceTargets NAMESPACE octrace:: DESTINATION ${OCTRACE_INSTALL_CMAKEDIR})

configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/octraceConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/octraceConfig.cmake
                              INSTALL_DESTINATION ${OCTRACE_INSTALL_CMAKEDIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/octraceConfigVersion.cmake
                                 VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/octraceConfig.cmake
              ${PROJECT_BINARY_DIR}/octraceConfigVersion.cmake
        DESTINATION ${OCTRACE_INSTALL_CMAKEDIR})
