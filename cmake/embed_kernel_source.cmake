# Embeds the OpenCL program into the backend at build time (DESIGN.md section 3).
#
#   octrace_embed_kernel_source(ENTRY <file> OUTPUT <header> [FLAT <file.cl>] DEPENDS <files...>)
#
# adds the build step that runs octrace_embed_kernel (backends/opencl/embed_kernel_main.cpp, built
# first): it flattens ENTRY and the kernel headers it includes into one source string and writes
# OUTPUT, a C++ header with the text and its hash (and FLAT, the text alone). The step reruns when
# ENTRY, any file in DEPENDS or the tool changes. The flattening rules are stated once, in
# backends/opencl/kernel_source.h; the backend applies the same code at run time for
# OCTRACE_KERNEL_SOURCE_DIR.
function(octrace_embed_kernel_source)
  cmake_parse_arguments(ARG "" "ENTRY;OUTPUT;FLAT" "DEPENDS" ${ARGN})
  if(NOT ARG_ENTRY OR NOT ARG_OUTPUT)
    message(FATAL_ERROR "octrace_embed_kernel_source: ENTRY and OUTPUT are required")
  endif()
  if(NOT TARGET octrace_embed_kernel)
    message(FATAL_ERROR "octrace_embed_kernel_source: the octrace_embed_kernel target must exist")
  endif()
  file(RELATIVE_PATH entry_rel "${PROJECT_SOURCE_DIR}" "${ARG_ENTRY}")
  add_custom_command(
    OUTPUT ${ARG_OUTPUT} ${ARG_FLAT}
    COMMAND octrace_embed_kernel ${PROJECT_SOURCE_DIR} ${entry_rel} ${ARG_OUTPUT} ${ARG_FLAT}
    DEPENDS octrace_embed_kernel ${ARG_ENTRY} ${ARG_DEPENDS}
    COMMENT "Flattening the OpenCL kernel source into ${ARG_OUTPUT}"
    VERBATIM)
endfunction()
