# The API reference (docs/library.md): `cmake --build <dir> --target octrace_docs` runs Doxygen
# (Debian: doxygen) on the public headers into <dir>/docs/api/html. Undocumented public members
# are warnings, and warnings fail the target, so the reference cannot fall behind the headers.
find_package(Doxygen QUIET)
if(NOT DOXYGEN_FOUND)
  message(STATUS "API reference: doxygen not found, so the octrace_docs target is not defined")
  return()
endif()
set(DOXYGEN_PROJECT_NAME octrace)
set(DOXYGEN_PROJECT_BRIEF "octree ray tracing on TBB, OpenCL and CUDA: the library API")
set(DOXYGEN_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/docs/api)
set(DOXYGEN_GENERATE_LATEX NO)
set(DOXYGEN_EXTRACT_ALL NO)
set(DOXYGEN_WARN_IF_UNDOCUMENTED YES)
set(DOXYGEN_WARN_AS_ERROR FAIL_ON_WARNINGS)
set(DOXYGEN_EXCLUDE_SYMBOLS "octrace::api::detail" "octrace::api::detail::*")
set(DOXYGEN_STRIP_FROM_INC_PATH ${PROJECT_SOURCE_DIR}/core/include)
set(DOXYGEN_FULL_PATH_NAMES YES)
set(DOXYGEN_STRIP_FROM_PATH ${PROJECT_SOURCE_DIR}/core/include)
set(DOXYGEN_QUIET YES)
doxygen_add_docs(octrace_docs ${PROJECT_SOURCE_DIR}/core/include/octrace/octrace.h
                 ${PROJECT_SOURCE_DIR}/core/include/octrace/error.h
                 COMMENT "API reference (Doxygen) into ${PROJECT_BINARY_DIR}/docs/api/html")
