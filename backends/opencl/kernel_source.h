// The OpenCL program text: an entry file with every `#include "name"` inlined, and the hash the
// program cache files it under. The build step (octrace_embed_kernel) and the run-time path
// (OCTRACE_KERNEL_SOURCE_DIR) both call flatten_kernel_tree, so an embedded text and a run-time
// flattening of the same tree are the same bytes with the same hash.
//
// Flattening rules, stated here and nowhere else:
//   - a line `#include "name"` is replaced by the flattened text of name, looked up first beside
//     the including file, then under <root>/core/ (so "kernel/geom/triangle.h" names
//     core/kernel/geom/triangle.h from any file);
//   - every file is inlined at most once (all kernel headers are include-guarded, so this only
//     saves text), and a file that is reached again is replaced by nothing;
//   - each file starts with `#line 1 "<path relative to root>"` and a `#line` directive follows
//     each inlined file, so that the OpenCL build log points at the original files and lines;
//   - carriage returns are dropped; any other line, including `#include <...>`, is copied
//     unchanged.
#pragma once

#include <filesystem>
#include <string>

namespace octrace::opencl_internal {

// The program text and the key the program cache files it under.
struct KernelSource {
  std::string text;
  std::string hash;    // kernel_source_hash(text)
  std::string origin;  // "embedded", or the entry file read at run time
};

// "fnv1a64:<16 hex digits>": FNV-1a, 64 bits, over the bytes of text. Not cryptographic; it only
// has to tell edited sources apart within one program cache.
std::string kernel_source_hash(const std::string& text);

// Flattens <root>/<entry> by the rules above; origin is the entry's path. Throws Error naming the
// file and line of an include that resolves to no file, or a file that cannot be read.
KernelSource flatten_kernel_tree(const std::filesystem::path& root, const std::string& entry);

}  // namespace octrace::opencl_internal
