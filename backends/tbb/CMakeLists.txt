# The TBB backend. tbb_entry.cpp is compiled once per entry of the variant list
# (cmake/octrace_kernel_variants.cmake) with that entry's layout, traversal and feature mask fixed;
# tbb_variants.cpp builds the matching table from the generated list, and the backend runs the one
# core's choose_kernel_variant picks.
add_library(octrace_backend_tbb STATIC tbb_backend.cpp tbb_variants.cpp)
target_include_directories(octrace_backend_tbb PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>)
target_link_libraries(octrace_backend_tbb PUBLIC octrace_core TBB::tbb PRIVATE octrace_backend_common)
target_compile_options(octrace_backend_tbb PRIVATE ${OCTRACE_HOST_FP_FLAGS} -Wall -Wextra)

# The default pairing's variants (sparse:ordered, every mask) are compiled a second time for
# x86-64-v3 (AVX2, FMA, POPCNT, BMI2), under the same contraction flags as every kernel copy
# (-ffp-contract=off but in the OCTRACE_KERNEL_CONTRACT check), so the wider copy inlines
# the kernel's fmaf and popcount instead of calling libm and libgcc and gives the same bits;
# tbb_variants.cpp picks that copy at run time only on a CPU that has the ISA, so the binary still
# runs on baseline x86-64 (docs/decisions.md). OCTRACE_TBB_ISA=baseline in the environment forces
# the baseline copies.
option(OCTRACE_TBB_WIDE_ISA "also compile the sparse:ordered TBB kernels for x86-64-v3" ON)
set(_oct_wide_inc "")
if(OCTRACE_TBB_WIDE_ISA AND NOT CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  message(STATUS "octrace: not an x86-64 host, so no x86-64-v3 TBB kernels")
  set(OCTRACE_TBB_WIDE_ISA OFF)
endif()
foreach(_variant IN LISTS OCTRACE_KERNEL_VARIANTS)
  octrace_variant_parts("${_variant}" _name _layout _traversal _mask)
  set(_lib octrace_tbb_kernel_${_name})
  add_library(${_lib} OBJECT tbb_entry.cpp)
  target_link_libraries(${_lib} PRIVATE octrace_core TBB::tbb)
  target_include_directories(${_lib} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${_lib} PRIVATE OCT_TBB_VARIANT=${_name} OCT_LAYOUT_FIXED=${_layout}
                                             OCT_TRAVERSAL_FIXED=${_traversal})
  if(NOT _mask STREQUAL "")
    target_compile_definitions(${_lib} PRIVATE "OCT_FEATURES_FIXED=(${_mask})")
  endif()
  target_compile_options(${_lib} PRIVATE ${OCTRACE_KERNEL_FP_FLAGS} -Wall -Wextra)
  # Never link-time optimized, whatever CMAKE_INTERPROCEDURAL_OPTIMIZATION says: under GCC 12's LTO
  # the TBB traces were 1.3x slower, even with the lane loops' tests always inlined
  # (docs/decisions.md), and an LTO partition must not mix the x86-64-v3 copies' code with the
  # baseline's.
  set_property(TARGET ${_lib} PROPERTY INTERPROCEDURAL_OPTIMIZATION OFF)
  target_sources(octrace_backend_tbb PRIVATE $<TARGET_OBJECTS:${_lib}>)
  if(OCTRACE_TBB_WIDE_ISA AND _name MATCHES "^sparse_ordered_")
    set(_wide ${_lib}_v3)
    add_library(${_wide} OBJECT tbb_entry.cpp)
    target_link_libraries(${_wide} PRIVATE octrace_core TBB::tbb)
    target_include_directories(${_wide} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_compile_definitions(${_wide} PRIVATE OCT_TBB_VARIANT=${_name}_v3 OCT_LAYOUT_FIXED=${_layout}
                                                OCT_TRAVERSAL_FIXED=${_traversal})
    if(NOT _mask STREQUAL "")
      target_compile_definitions(${_wide} PRIVATE "OCT_FEATURES_FIXED=(${_mask})")
    endif()
    target_compile_options(${_wide} PRIVATE ${OCTRACE_KERNEL_FP_FLAGS} -march=x86-64-v3 -Wall -Wextra)
    set_property(TARGET ${_wide} PROPERTY INTERPROCEDURAL_OPTIMIZATION OFF)
    target_sources(octrace_backend_tbb PRIVATE $<TARGET_OBJECTS:${_wide}>)
    string(APPEND _oct_wide_inc "OCT_TBB_WIDE(${_name})\n")
  endif()
endforeach()
# The x86-64-v3 copies, one OCT_TBB_WIDE(name) line each, for tbb_variants.cpp.
file(GENERATE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/generated/tbb_wide_variants.inc CONTENT "${_oct_wide_inc}")
target_include_directories(octrace_backend_tbb PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
