// Helpers shared by the tests: where the real models are, scratch files, small scenes.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <tuple>
#include <vector>

#include "octrace/kernel_types.h"
#include "octrace/octree_layout.h"
#include "octrace/scene.h"

namespace octrace::test {

// ../shared/models relative to the source root, or empty when the folder is absent.
std::filesystem::path models_dir();

// Path of a real model, or empty when it is absent (use OCT_MODEL_OR_SKIP in a test body).
std::filesystem::path model_path(const std::string& file);

// This test's scratch directory (under the build tree), emptied on first use in the test.
std::filesystem::path scratch_dir();

// Writes text or bytes to a file in scratch_dir() and returns its path.
std::filesystem::path write_scratch(const std::string& name, const std::string& contents);

// The whole content of a file (empty when it cannot be read).
std::string slurp(const std::filesystem::path& p);

// The octrace binary ($OCTRACE_EXE, else the build tree's apps/octrace) run with `args` through
// the shell, after `prefix` (environment assignments, `timeout 20`); its exit code (-1 when it
// did not exit normally) and stdout and stderr together.
struct CommandResult {
  int code;
  std::string out;
};
CommandResult run_octrace(const std::string& args, const std::string& prefix = "");
std::string octrace_exe();

// n rays from inside and around the scene's bounds (grown by 10% each side) in random directions,
// a quarter of them with an exact +0 or -0 component (axis-aligned cameras make those every
// frame); tmin 0, tmax infinity. The same seed gives the same rays.
std::vector<OctRay> probe_rays(const Scene& s, std::size_t n, std::uint32_t seed);

// The parameter of the tests that run on every backend (tbb, opencl, cuda: those not usable here
// skip) through every layout:traversal pairing, and its test-name suffix ("tbb_sparse_ordered").
using BackendPairing = std::tuple<std::string, Layout, Traversal>;
std::vector<BackendPairing> every_backend_pairing();
std::string backend_pairing_name(const testing::TestParamInfo<BackendPairing>& info);

}  // namespace octrace::test

// Skips the current test with a reason when the model is absent; otherwise defines `var`.
#define OCT_MODEL_OR_SKIP(var, file)                                   \
  const std::filesystem::path var = ::octrace::test::model_path(file); \
  if (var.empty()) GTEST_SKIP() << "model " << (file) << " not found: ../shared/models is absent"
