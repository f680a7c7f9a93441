// What the benchmark programs share: their main, which turns an exception (a validation failure,
// a bad option, a missing file) into a message naming the program and exit status 2, and the
// skipping of a backend that cannot run here, and the writing of their result tables.
#pragma once

#include <cstdio>
#include <exception>
#include <memory>
#include <string>

#include "octrace/error.h"
#include "octrace/image_io.h"
#include "octrace/registry.h"

namespace octrace::bench {

inline int guarded_main(const char* program, int (*run)(int, char**), int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: error: %s\n", program, e.what());
    return 2;
  }
}

// The backend, or nullptr after saying on stderr why it is skipped (not compiled, no device).
inline std::unique_ptr<Backend> backend_or_skip(const std::string& name) {
  try {
    return create_backend(name);
  } catch (const BackendUnavailable& e) {
    std::fprintf(stderr, "skipping backend %s: %s\n", name.c_str(), e.what());
    return nullptr;
  }
}

// The Markdown table to stdout, and both tables to the files asked for (empty: not asked).
inline void write_tables(const std::string& csv_path, const std::string& csv,
                         const std::string& md_path, const std::string& md) {
  std::fputs(md.c_str(), stdout);
  if (!csv_path.empty()) write_file_atomic(csv_path, csv);
  if (!md_path.empty()) write_file_atomic(md_path, md);
}

}  // namespace octrace::bench
