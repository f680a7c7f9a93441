# The TBB backend. tbb_entry.cpp is compiled once per entry of the variant list
# (cmake/octrace_kernel_variants.cmake) with that entry's layout, traversal and feature mask fixed;
# tbb_variants.cpp builds the matching table from the generated list, and the backend runs the one
# core's choose_kernel_variant picks.
add_library(octrace_backend_tbb STATIC tbb_backend.cpp tbb_variants.cpp)
target_include_directories(octrace_backend_tbb PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>)
target_link_libraries(octrace_backend_tbb PUBLIC octrace_core TBB::tbb PRIVATE octrace_backend_common)
target_compile_options(octrace_backend_tbb PRIVATE ${OCTRACE_HOST_FP_FLAGS} -Wall -Wextra)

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
  target_sources(octrace_backend_tbb PRIVATE $<TARGET_OBJECTS:${_lib}>)
endforeach()
