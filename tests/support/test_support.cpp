#include "test_support.h"

#include <sys/wait.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <set>
#include <sstream>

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

std::string octrace_exe() {
  const char* e = std::getenv("OCTRACE_EXE");
  return e ? e : std::string(OCTRACE_BINARY_DIR) + "/apps/octrace";
}

CommandResult run_octrace(const std::string& args, const std::string& prefix) {
  const std::string cmd = prefix + " " + octrace_exe() + " " + args + " 2>&1";
  CommandResult r{-1, {}};
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf{};
  std::size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::vector<OctRay> probe_rays(const Scene& s, std::size_t n, std::uint32_t seed) {
  const Bounds b = s.bounds();
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f), sd(-1.0f, 1.0f);
  std::vector<OctRay> rays;
  for (std::size_t i = 0; i < n; ++i) {
    const glm::vec3 o =
        b.lo + (b.hi - b.lo) * glm::vec3(u(rng), u(rng), u(rng)) * 1.2f - (b.hi - b.lo) * 0.1f;
    glm::vec3 d(sd(rng), sd(rng), sd(rng));
    if (i % 4 == 0) d[i / 4 % 3] = (i & 8) ? -0.0f : 0.0f;
    if (d == glm::vec3(0.0f)) d.x = 1.0f;
    rays.push_back(OctRay{float4{o.x, o.y, o.z, 0.0f}, float4{d.x, d.y, d.z, INFINITY}});
  }
  return rays;
}

std::string slurp(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

std::vector<BackendPairing> every_backend_pairing() {
  std::vector<BackendPairing> v;
  for (const char* backend : {"tbb", "opencl", "cuda"})
    for (const auto& [layout, traversal] : layout_traversal_pairs())
      v.emplace_back(backend, layout, traversal);
  return v;
}

std::string backend_pairing_name(const testing::TestParamInfo<BackendPairing>& info) {
  return std::get<0>(info.param) + "_" + layout_name(std::get<1>(info.param)) + "_" +
         traversal_name(std::get<2>(info.param));
}

}  // namespace octrace::test
