// The benchmarks' main: run, and turn an exception (a validation failure, a bad option, a missing
// file) into a message naming the program and exit status 2.
#pragma once

#include <cstdio>
#include <exception>

namespace octrace::bench {

inline int guarded_main(const char* program, int (*run)(int, char**), int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: error: %s\n", program, e.what());
    return 2;
  }
}

}  // namespace octrace::bench
