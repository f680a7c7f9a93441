file(GLOB_RECURSE OCTRACE_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(octrace_core STATIC ${OCTRACE_CORE_SOURCES})
# core/include holds the public host API; core/ itself makes the shared kernel headers reachable
# as "kernel/..." (the kernel's one include root); the generated folder holds the variant list.
# BUILD_INTERFACE: an installed consumer sees only the public API headers (api/CMakeLists.txt).
target_include_directories(octrace_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                              $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
                                              $<BUILD_INTERFACE:${OCTRACE_GENERATED_INCLUDE_DIR}>)
target_link_libraries(octrace_core PUBLIC glm::glm fmt::fmt PRIVATE PNG::PNG TBB::tbb)
target_compile_options(octrace_core PRIVATE ${OCTRACE_HOST_FP_FLAGS} -Wall -Wextra)
