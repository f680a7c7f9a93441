// Shared by the libFuzzer harnesses: the loaders read files, so each input is written to a file in
// a per-process scratch folder first. Every octrace exception is an expected outcome for hostile
// input; anything else (a crash, a sanitizer report, another exception type) is a finding.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "octrace/file_io.h"

namespace octrace::fuzz {

inline const std::filesystem::path& scratch() {
  static const std::filesystem::path dir = [] {
    auto d = std::filesystem::temp_directory_path() /
             ("octrace-fuzz-" + std::to_string(static_cast<long>(::getpid())));
    std::filesystem::create_directories(d);
    // A small budget keeps hostile counts (a billion points) from running for minutes.
    set_memory_budget(std::uint64_t{256} << 20);
    return d;
  }();
  return dir;
}

inline std::string write(const std::string& name, const std::uint8_t* data, std::size_t size) {
  const auto p = scratch() / name;
  std::ofstream f(p, std::ios::binary | std::ios::trunc);
  f.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return p.string();
}

}  // namespace octrace::fuzz
