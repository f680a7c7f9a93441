#include "test_support.h"

#include <fstream>
#include <set>

namespace octrace::test {

std::filesystem::path models_dir() {
  std::filesystem::path p = std::filesystem::path(OCTRACE_SOURCE_DIR) / ".." / "shared" / "models";
  std::error_code ec;
  if (std::filesystem::is_directory(p, ec)) return std::filesystem::canonical(p);
  return {};
}

std::filesystem::path model_path(const std::string& file) {
  auto dir = models_dir();
  if (dir.empty()) return {};
  auto p = dir / file;
  return std::filesystem::exists(p) ? p : std::filesystem::path{};
}

std::filesystem::path scratch_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = info ? std::string(info->test_suite_name()) + "." + info->name() : "global";
  for (char& c : name)
    if (c == '/') c = '_';
  auto p = std::filesystem::path(OCTRACE_BINARY_DIR) / "test-scratch" / name;
  // Emptied the first time a test asks, so files written earlier in the same test stay.
  static std::set<std::string> cleaned;
  if (cleaned.insert(name).second) std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p;
}

std::filesystem::path write_scratch(const std::string& name, const std::string& contents) {
  auto p = scratch_dir() / name;
  std::ofstream f(p, std::ios::binary);
  f << contents;
  return p;
}

}  // namespace octrace::test
