# The CUDA backend (DESIGN.md sections 3, 5, 6). Built whenever nvcc is found (OCTRACE_WITH_CUDA
# AUTO), required with ON. It compiles and links without a GPU; at run time a machine without a
# device reports "compiled, but no CUDA device" instead of failing.
#
# nvcc is often installed outside PATH (/usr/local/cuda/bin): look there, and in CUDAToolkit_ROOT
# or CUDA_PATH, before asking check_language.
include(CheckLanguage)
if(NOT CMAKE_CUDA_COMPILER AND NOT DEFINED ENV{CUDACXX})
  set(_octrace_nvcc_hints "")
  foreach(_root "${CUDAToolkit_ROOT}" "$ENV{CUDAToolkit_ROOT}" "$ENV{CUDA_PATH}" "/usr/local/cuda")
    if(NOT _root STREQUAL "" AND EXISTS "${_root}/bin/nvcc")
      list(APPEND _octrace_nvcc_hints "${_root}/bin/nvcc")
    endif()
  endforeach()
  if(_octrace_nvcc_hints)
    list(GET _octrace_nvcc_hints 0 _octrace_nvcc)
    set(CMAKE_CUDA_COMPILER "${_octrace_nvcc}" CACHE FILEPATH "CUDA compiler (nvcc)")
  endif()
endif()
check_language(CUDA)
string(TOUPPER "${OCTRACE_WITH_CUDA}" _octrace_with_cuda)
if(NOT CMAKE_CUDA_COMPILER)
  if(_octrace_with_cuda MATCHES "^(ON|YES|TRUE|Y|1)$")
    message(FATAL_ERROR "OCTRACE_WITH_CUDA=ON but no CUDA compiler was found: put nvcc on PATH or "
                        "set CMAKE_CUDA_COMPILER, CUDAToolkit_ROOT or CUDA_PATH")
  endif()
  message(STATUS "CUDA backend: nvcc not found, not building it (OCTRACE_WITH_CUDA=${OCTRACE_WITH_CUDA})")
  return()
endif()

# A100 (8.0) and H100/H200 (9.0). Each entry embeds SASS plus PTX, so newer GPUs JIT the PTX.
set(OCTRACE_CUDA_ARCHITECTURES "80;90" CACHE STRING "CUDA architectures of the CUDA backend's kernels")
option(OCTRACE_CUDA_LINEINFO "Compile the CUDA kernels with -lineinfo (for profilers)" OFF)

enable_language(CUDA)
find_package(CUDAToolkit REQUIRED)
message(STATUS "CUDA backend: nvcc ${CMAKE_CUDA_COMPILER_VERSION} (${CMAKE_CUDA_COMPILER}), "
               "architectures ${OCTRACE_CUDA_ARCHITECTURES}")

# Kernel variants (DESIGN.md section 6): one translation unit per entry of the variant list
# (cmake/octrace_kernel_variants.cmake), generated from kernel/entry_variant.cu.in so that they
# compile in parallel; cuda_variants.cpp builds the host's table from the same list, and core's
# choose_kernel_variant picks the entry.
set(_octrace_cuda_gen_dir ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(_octrace_cuda_variant_sources "")
foreach(_variant IN LISTS OCTRACE_KERNEL_VARIANTS)
  octrace_variant_parts("${_variant}" OCT_CUDA_VARIANT_NAME OCT_CUDA_LAYOUT_ID OCT_CUDA_TRAVERSAL_ID _mask)
  if(_mask STREQUAL "")
    set(OCT_CUDA_FEATURES_DEFINE "/* generic: OCT_HAS_FEATURE tests the scene's mask at run time */")
  else()
    set(OCT_CUDA_FEATURES_DEFINE "#define OCT_FEATURES_FIXED (${_mask})")
  endif()
  set(OCT_CUDA_ENTRY_BODY ${CMAKE_CURRENT_SOURCE_DIR}/kernel/entry_body.cuh)
  set(_out ${_octrace_cuda_gen_dir}/entry_${OCT_CUDA_VARIANT_NAME}.cu)
  configure_file(kernel/entry_variant.cu.in ${_out} @ONLY)
  list(APPEND _octrace_cuda_variant_sources ${_out})
endforeach()

add_library(octrace_backend_cuda STATIC
  cuda_backend.cpp
  cuda_api.cpp
  cuda_variants.cpp
  kernel/entry_probe.cu
  kernel/display.cu
  ${_octrace_cuda_variant_sources})
# registry.cpp and the tests include "cuda_backend.h".
target_include_directories(octrace_backend_cuda PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
                           PRIVATE ${_octrace_cuda_gen_dir})
target_link_libraries(octrace_backend_cuda PUBLIC octrace_core CUDA::cudart_static
                      PRIVATE octrace_backend_common)
set_target_properties(octrace_backend_cuda PROPERTIES
  CUDA_ARCHITECTURES "${OCTRACE_CUDA_ARCHITECTURES}"
  CUDA_STANDARD 17
  CUDA_STANDARD_REQUIRED ON
  CUDA_EXTENSIONS OFF
  CUDA_SEPARABLE_COMPILATION OFF)
# Cross-checks need the same rounding as the host (DESIGN.md section 5; kernel/compat.h):
# no contraction into FMA, IEEE division and square root, denormals kept; no fast-math options.
target_compile_options(octrace_backend_cuda PRIVATE
  "$<$<COMPILE_LANGUAGE:CUDA>:--fmad=false;--prec-div=true;--prec-sqrt=true;--ftz=false>"
  "$<$<COMPILE_LANGUAGE:CUDA>:-Xcompiler=-ffp-contract=off>"
  "$<$<AND:$<COMPILE_LANGUAGE:CUDA>,$<BOOL:${OCTRACE_CUDA_LINEINFO}>>:-lineinfo>"
  "$<$<COMPILE_LANGUAGE:CXX>:${OCTRACE_HOST_FP_FLAGS};-Wall;-Wextra>")
string(REPLACE ";" "," _octrace_cuda_arch_string "${OCTRACE_CUDA_ARCHITECTURES}")
target_compile_definitions(octrace_backend_cuda PRIVATE
  OCTRACE_CUDA_ARCHITECTURES_STRING="${_octrace_cuda_arch_string}")
