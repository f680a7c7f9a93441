# CTest `library_install_examples`: what an out-of-tree consumer does. Installs the build tree
# into a fresh prefix, configures the two projects of examples/ against it with
# find_package(octrace CONFIG REQUIRED), builds them and runs them. Run with cmake -P and
#   -DBUILD_DIR= -DSOURCE_DIR= -DWORK_DIR= -DGENERATOR= [-DLAUNCHER=] [-DEXTRA_FLAGS=]
foreach(var BUILD_DIR SOURCE_DIR WORK_DIR GENERATOR)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "install_consumer.cmake: -D${var}= is required")
  endif()
endforeach()
file(REMOVE_RECURSE ${WORK_DIR})
set(prefix ${WORK_DIR}/prefix)
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix}
                OUTPUT_QUIET COMMAND_ERROR_IS_FATAL ANY)
# Only the public API headers may be installed: a consumer must not need the internals.
file(GLOB_RECURSE headers RELATIVE ${prefix}/include ${prefix}/include/*)
list(SORT headers)
if(NOT headers STREQUAL "octrace/error.h;octrace/octrace.h")
  message(FATAL_ERROR "installed headers are '${headers}', expected octrace/error.h;octrace/octrace.h")
endif()
foreach(example render_backends trace_rays)
  set(bin ${WORK_DIR}/${example})
  set(args -S ${SOURCE_DIR}/examples/${example} -B ${bin} -G ${GENERATOR}
           -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH=${prefix})
  if(LAUNCHER)
    list(APPEND args -DCMAKE_CXX_COMPILER_LAUNCHER=${LAUNCHER})
  endif()
  if(EXTRA_FLAGS)
    list(APPEND args "-DCMAKE_CXX_FLAGS=${EXTRA_FLAGS}" "-DCMAKE_EXE_LINKER_FLAGS=${EXTRA_FLAGS}")
  endif()
  execute_process(COMMAND ${CMAKE_COMMAND} ${args} OUTPUT_QUIET COMMAND_ERROR_IS_FATAL ANY)
  execute_process(COMMAND ${CMAKE_COMMAND} --build ${bin} -j2 OUTPUT_QUIET COMMAND_ERROR_IS_FATAL ANY)
endforeach()
execute_process(COMMAND ${WORK_DIR}/render_backends/render_backends builtin:room 32
                COMMAND_ERROR_IS_FATAL ANY)
execute_process(COMMAND ${WORK_DIR}/trace_rays/trace_rays COMMAND_ERROR_IS_FATAL ANY)
message(STATUS "install_consumer: installed, built and ran both examples against ${prefix}")
