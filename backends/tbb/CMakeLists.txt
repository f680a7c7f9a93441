# The TBB backend. tbb_entry.cpp is compiled once per feature variant (DESIGN.md section 6); the
# backend picks the smallest variant whose mask covers the scene.
set(OCTRACE_TBB_VARIANTS
  "generic:"
  "triangles:OCT_FEATURES_FIXED=(OCT_FEATURE_TRIANGLES|OCT_FEATURE_SPECULAR|OCT_FEATURE_SHADOWS)"
  "spheres:OCT_FEATURES_FIXED=(OCT_FEATURE_SPHERES|OCT_FEATURE_SPECULAR|OCT_FEATURE_SHADOWS)")

add_library(octrace_backend_tbb STATIC tbb_backend.cpp)
target_include_directories(octrace_backend_tbb PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(octrace_backend_tbb PUBLIC octrace_core TBB::tbb)
target_compile_options(octrace_backend_tbb PRIVATE ${OCTRACE_HOST_FP_FLAGS} -Wall -Wextra)

foreach(variant ${OCTRACE_TBB_VARIANTS})
  string(REPLACE ":" ";" parts "${variant}")
  list(GET parts 0 vname)
  list(LENGTH parts nparts)
  set(lib octrace_tbb_kernel_${vname})
  add_library(${lib} OBJECT tbb_entry.cpp)
  target_link_libraries(${lib} PRIVATE octrace_core TBB::tbb)
  target_include_directories(${lib} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${lib} PRIVATE OCT_TBB_VARIANT=${vname})
  if(nparts GREATER 1)
    list(GET parts 1 vdef)
    if(NOT vdef STREQUAL "")
      target_compile_definitions(${lib} PRIVATE "${vdef}")
    endif()
  endif()
  target_compile_options(${lib} PRIVATE ${OCTRACE_HOST_FP_FLAGS} -Wall -Wextra)
  target_sources(octrace_backend_tbb PRIVATE $<TARGET_OBJECTS:${lib}>)
endforeach()
