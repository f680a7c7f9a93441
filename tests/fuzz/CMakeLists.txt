# libFuzzer harnesses for the inputs a user hands octrace (docs/reliability.md): the PLY, OBJ+MTL
# and JSON loaders, the rays file reader and the command-line parser. Built with -DOCTRACE_FUZZ=ON
# by a compiler that links -fsanitize=fuzzer (Debian: clang-14 with libclang-rt-14-dev; the
# `fuzz` preset); each harness is a CTest test (label fuzz) that fuzzes for OCTRACE_FUZZ_SECONDS
# from the seed corpus in corpus/<target>/, and another that replays the inputs once found to
# crash (regressions/<target>/).
include(CheckCXXSourceCompiles)
set(CMAKE_REQUIRED_FLAGS "-fsanitize=fuzzer")
check_cxx_source_compiles("#include <cstddef>
#include <cstdint>
extern \"C\" int LLVMFuzzerTestOneInput(const std::uint8_t*, std::size_t) { return 0; }"
                          OCTRACE_HAVE_LIBFUZZER)
unset(CMAKE_REQUIRED_FLAGS)
if(NOT OCTRACE_HAVE_LIBFUZZER)
  message(STATUS "octrace: OCTRACE_FUZZ=ON, but ${CMAKE_CXX_COMPILER} cannot link -fsanitize=fuzzer "
                 "(configure with clang++-14 and install libclang-rt-14-dev, or use the fuzz preset); "
                 "no fuzz targets are built")
  return()
endif()

set(OCTRACE_FUZZ_SECONDS 10 CACHE STRING "Seconds each fuzz test fuzzes")
# Coverage and the sanitizers in the code under test; the backends only link, uninstrumented.
set(OCTRACE_FUZZ_FLAGS -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                       -fno-omit-frame-pointer)
foreach(lib octrace_core octrace_scenes octrace_cli)
  target_compile_options(${lib} PRIVATE ${OCTRACE_FUZZ_FLAGS})
endforeach()

add_custom_target(octrace_fuzz)
foreach(target ply obj json rays cli)
  set(exe fuzz_${target})
  add_executable(${exe} fuzz_${target}.cpp)
  target_include_directories(${exe} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(${exe} PRIVATE ${OCTRACE_FUZZ_FLAGS})
  target_link_options(${exe} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(${exe} PRIVATE octrace_scenes)
  if(target STREQUAL "cli")
    target_link_libraries(${exe} PRIVATE octrace_cli)
  endif()
  add_dependencies(octrace_fuzz ${exe})
  # New inputs go to the build tree's corpus; the seeds in the source tree are only read.
  set(work ${CMAKE_CURRENT_BINARY_DIR}/corpus/${target})
  file(MAKE_DIRECTORY ${work})
  add_test(NAME fuzz_${target}
           COMMAND ${exe} -max_total_time=${OCTRACE_FUZZ_SECONDS} -timeout=20 -rss_limit_mb=2048
                   -max_len=65536 -print_final_stats=1
                   -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/${exe}-
                   ${work} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target})
  set_tests_properties(fuzz_${target} PROPERTIES LABELS fuzz TIMEOUT 120)
  set(regressions ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${target})
  if(IS_DIRECTORY ${regressions})
    file(GLOB found CONFIGURE_DEPENDS ${regressions}/*)
    if(found)
      add_test(NAME fuzz_${target}_regressions COMMAND ${exe} ${found})
      set_tests_properties(fuzz_${target}_regressions PROPERTIES LABELS fuzz TIMEOUT 120)
    endif()
  endif()
endforeach()
