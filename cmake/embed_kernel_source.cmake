# Flattens an OpenCL entry file and the shared kernel headers it includes into one source string,
# embedded in a generated C++ header with its SHA-256 (DESIGN.md section 3).
#
# Two uses:
#   include(embed_kernel_source) in a CMakeLists.txt defines octrace_embed_kernel_source(), which
#   adds the build step;
#   cmake -DENTRY=<entry.cl> -DROOT=<repo root> -DOUTPUT=<header> [-DFLAT=<file.cl>]
#         -P embed_kernel_source.cmake
#   is that step: it runs at build time, whenever the entry file, a header under core/kernel or a
#   file under backends/opencl/kernel changes.
#
# Flattening rules (backends/opencl/opencl_backend.cpp implements the same ones at run time for
# OCTRACE_KERNEL_SOURCE_DIR, and a test checks that both give the same text):
#   - a line `#include "name"` is replaced by the flattened text of name, looked up first beside
#     the including file, then under <root>/core/;
#   - every file is inlined at most once (all kernel headers are include-guarded, so this only
#     saves text), and a file that is reached again is replaced by nothing;
#   - `#line` directives with root-relative paths keep the OpenCL build log pointing at the
#     original files and lines;
#   - any other line, including `#include <...>`, is copied unchanged.

if(CMAKE_SCRIPT_MODE_FILE)
  set(_oct_embed_script_mode TRUE)
else()
  set(_oct_embed_script_mode FALSE)
endif()

if(NOT _oct_embed_script_mode)
  set(OCTRACE_EMBED_KERNEL_SCRIPT ${CMAKE_CURRENT_LIST_FILE})

  # octrace_embed_kernel_source(ENTRY <file> OUTPUT <header> [FLAT <file.cl>] DEPENDS <files...>)
  function(octrace_embed_kernel_source)
    cmake_parse_arguments(ARG "" "ENTRY;OUTPUT;FLAT" "DEPENDS" ${ARGN})
    if(NOT ARG_ENTRY OR NOT ARG_OUTPUT)
      message(FATAL_ERROR "octrace_embed_kernel_source: ENTRY and OUTPUT are required")
    endif()
    set(flat_arg "")
    set(flat_out "")
    if(ARG_FLAT)
      set(flat_arg "-DFLAT=${ARG_FLAT}")
      set(flat_out ${ARG_FLAT})
    endif()
    add_custom_command(
      OUTPUT ${ARG_OUTPUT} ${flat_out}
      COMMAND ${CMAKE_COMMAND} -DENTRY=${ARG_ENTRY} -DROOT=${PROJECT_SOURCE_DIR}
              -DOUTPUT=${ARG_OUTPUT} ${flat_arg} -P ${OCTRACE_EMBED_KERNEL_SCRIPT}
      DEPENDS ${ARG_ENTRY} ${ARG_DEPENDS} ${OCTRACE_EMBED_KERNEL_SCRIPT}
      COMMENT "Flattening the OpenCL kernel source into ${ARG_OUTPUT}"
      VERBATIM)
  endfunction()
  return()
endif()

# ---- script mode -------------------------------------------------------------------------------

cmake_minimum_required(VERSION 3.25)

foreach(var ENTRY ROOT OUTPUT)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "embed_kernel_source.cmake: -D${var}=... is required")
  endif()
endforeach()
file(REAL_PATH "${ROOT}" ROOT)

# CMake lists split on ';' and treat '\' and brackets specially; the C source has all of them. Each
# is swapped for a control character while the text is a list of lines, and swapped back at the end.
string(ASCII 1 _oct_bs)
string(ASCII 2 _oct_semi)
string(ASCII 3 _oct_lbr)
string(ASCII 4 _oct_rbr)

set_property(GLOBAL PROPERTY OCT_FLAT_TEXT "")
set_property(GLOBAL PROPERTY OCT_FLAT_SEEN "")

function(_oct_flatten file)
  file(REAL_PATH "${file}" file)
  get_property(seen GLOBAL PROPERTY OCT_FLAT_SEEN)
  if(file IN_LIST seen)
    return()
  endif()
  set_property(GLOBAL APPEND PROPERTY OCT_FLAT_SEEN "${file}")
  file(RELATIVE_PATH rel "${ROOT}" "${file}")
  get_filename_component(dir "${file}" DIRECTORY)

  file(READ "${file}" text)
  if(text MATCHES "[${_oct_bs}-${_oct_rbr}]")
    message(FATAL_ERROR "${rel}: control characters 1..4 are not allowed in kernel sources")
  endif()
  string(REPLACE "\r" "" text "${text}")
  string(REPLACE "\\" "${_oct_bs}" text "${text}")
  string(REPLACE ";" "${_oct_semi}" text "${text}")
  string(REPLACE "[" "${_oct_lbr}" text "${text}")
  string(REPLACE "]" "${_oct_rbr}" text "${text}")
  # A final newline would otherwise produce one empty extra line.
  string(REGEX REPLACE "\n$" "" text "${text}")
  string(REPLACE "\n" ";" lines "${text}")

  set(out "#line 1 \"${rel}\"\n")
  set(lineno 0)
  foreach(line IN LISTS lines)
    math(EXPR lineno "${lineno} + 1")
    if(line MATCHES "^[ \t]*#[ \t]*include[ \t]*\"([^\"]+)\"")
      set(name "${CMAKE_MATCH_1}")
      if(EXISTS "${dir}/${name}" AND NOT IS_DIRECTORY "${dir}/${name}")
        set(target "${dir}/${name}")
      elseif(EXISTS "${ROOT}/core/${name}" AND NOT IS_DIRECTORY "${ROOT}/core/${name}")
        set(target "${ROOT}/core/${name}")
      else()
        message(FATAL_ERROR "${rel}:${lineno}: cannot find \"${name}\" beside the file or under core/")
      endif()
      set_property(GLOBAL APPEND_STRING PROPERTY OCT_FLAT_TEXT "${out}")
      _oct_flatten("${target}")
      math(EXPR next "${lineno} + 1")
      set(out "#line ${next} \"${rel}\"\n")
    else()
      string(APPEND out "${line}\n")
    endif()
  endforeach()
  set_property(GLOBAL APPEND_STRING PROPERTY OCT_FLAT_TEXT "${out}")
endfunction()

_oct_flatten("${ENTRY}")
get_property(source GLOBAL PROPERTY OCT_FLAT_TEXT)
string(REPLACE "${_oct_bs}" "\\" source "${source}")
string(REPLACE "${_oct_semi}" ";" source "${source}")
string(REPLACE "${_oct_lbr}" "[" source "${source}")
string(REPLACE "${_oct_rbr}" "]" source "${source}")

string(SHA256 hash "${source}")
file(RELATIVE_PATH entry_rel "${ROOT}" "${ENTRY}")

# The source goes into the header as adjacent raw string literals of at most 8000 characters each,
# which the compiler joins; the delimiter must not occur in the text.
set(delim "octcl")
string(FIND "${source}" ")${delim}\"" bad)
if(NOT bad EQUAL -1)
  message(FATAL_ERROR "the flattened kernel source contains the raw-string terminator )${delim}\"")
endif()
string(LENGTH "${source}" total)
set(chunks "")
set(pos 0)
while(pos LESS total)
  string(SUBSTRING "${source}" ${pos} 8000 piece)
  string(APPEND chunks "    R\"${delim}(${piece})${delim}\"\n")
  math(EXPR pos "${pos} + 8000")
endwhile()
if(total EQUAL 0)
  set(chunks "    \"\"\n")
endif()

set(header "// Generated by cmake/embed_kernel_source.cmake from ${entry_rel}; do not edit.
#pragma once

namespace octrace::opencl_embedded {

// The flattened OpenCL program (${total} characters).
inline constexpr char kKernelSource[] =
${chunks};

// SHA-256 of kKernelSource, the program cache's key for this text.
inline constexpr char kKernelSourceSha256[] = \"${hash}\";

// The file the flattening started from, relative to the source tree.
inline constexpr char kKernelEntry[] = \"${entry_rel}\";

}  // namespace octrace::opencl_embedded
")

# Written through a temporary so that an unchanged source does not rebuild the backend.
file(WRITE "${OUTPUT}.tmp" "${header}")
file(COPY_FILE "${OUTPUT}.tmp" "${OUTPUT}" ONLY_IF_DIFFERENT)
file(REMOVE "${OUTPUT}.tmp")
if(DEFINED FLAT)
  file(WRITE "${FLAT}.tmp" "${source}")
  file(COPY_FILE "${FLAT}.tmp" "${FLAT}" ONLY_IF_DIFFERENT)
  file(REMOVE "${FLAT}.tmp")
endif()
