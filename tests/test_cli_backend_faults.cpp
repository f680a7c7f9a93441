// Backends failing safely (issue 11, docs/reliability.md "Backends"): an OpenCL program that does
// not build, a device out of memory or lost, a host out of memory on TBB, CUDA without a device.
// The faults are made by the test hook OCTRACE_TEST_FAULT (backends/common/test_fault.h), which
// makes the real API call fail, or answers as the call does when it fails, inside the backend
// glue. Each must end in a message naming the backend and what failed, a non-zero exit, and no
// output file created or changed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "octrace/image_io.h"
#include "test_support.h"

namespace octrace {
namespace {

namespace fs = std::filesystem;
using test::run_octrace;
using test::scratch_dir;
using test::write_scratch;

using test::slurp;

// "usable" in `octrace info`'s line of the backend.
bool usable(const std::string& backend) {
  static const std::string info = run_octrace("info").out;
  std::string padded = backend;
  padded.resize(8, ' ');
  return info.find("  " + padded + "usable") != std::string::npos;
}

#define BACKEND_OR_SKIP(name) \
  if (!usable(name)) GTEST_SKIP() << "the " << (name) << " backend is not usable here"

std::vector<fs::path> listing() {
  std::vector<fs::path> v;
  for (const auto& e : fs::directory_iterator(scratch_dir())) v.push_back(e.path());
  std::sort(v.begin(), v.end());
  return v;
}

// The outputs of a render: an old PNG that must stay byte for byte, and a stats and a hits file
// that must not appear.
struct RenderOutputs {
  fs::path png = write_scratch("old.png", "old png");
  fs::path stats = scratch_dir() / "s.json";
  fs::path hits = scratch_dir() / "h.bin";
  std::string args() const {
    return " -o " + png.string() + " --stats-json " + stats.string() + " --hits " + hits.string();
  }
};

// Runs `args` with OCTRACE_TEST_FAULT=fault and expects exit status `code`, every one of `words`
// in the output, and the scratch folder as it was, with the old PNG unchanged.
void expect_fault(const std::string& fault, const std::string& args,
                  const std::vector<std::string>& words, int code = 2) {
  SCOPED_TRACE("OCTRACE_TEST_FAULT=" + fault + " octrace " + args);
  const std::vector<fs::path> before = listing();
  const auto r = run_octrace(args, fault.empty() ? "" : "OCTRACE_TEST_FAULT=" + fault);
  EXPECT_EQ(r.code, code) << r.out;
  for (const auto& w : words) EXPECT_NE(r.out.find(w), std::string::npos) << w << "\n" << r.out;
  EXPECT_EQ(listing(), before) << "the failed run created or removed files";
  const fs::path old_png = scratch_dir() / "old.png";
  if (fs::exists(old_png)) EXPECT_EQ(slurp(old_png), "old png");
}

const std::string kRender = "render builtin:room --width 8 --height 8";
const std::string kCheck = "check builtin:room --width 8 --height 8 --frames 1";

// A rays file of two rays into the room, for trace.
fs::path rays_file() {
  const auto rays = scratch_dir() / "r.rays";
  write_rays(rays.string(), {OctRay{float4{0, 0, 5, 0}, float4{0, 0, -1, INFINITY}},
                             OctRay{float4{0, 0, 5, 0}, float4{0.1f, 0, -1, INFINITY}}});
  return rays;
}

TEST(CliBackendFaults, OpenclProgramThatDoesNotBuild) {
  BACKEND_OR_SKIP("opencl");
  const RenderOutputs out;
  // The same command without the fault renders, so what fails below is the fault.
  const auto ok =
      run_octrace(kRender + " --backend opencl -o " + (scratch_dir() / "ok.png").string());
  ASSERT_EQ(ok.code, 0) << ok.out;
  fs::remove(scratch_dir() / "ok.png");
  // The log is the device compiler's own, which shows that clBuildProgram really failed.
  const std::vector<std::string> words = {
      "opencl: clBuildProgram failed: CL_BUILD_PROGRAM_FAILURE (-11)",
      "build log:", "OCTRACE_TEST_FAULT=opencl-build: a build failure injected"};
  expect_fault("opencl-build", kRender + " --backend opencl" + out.args(), words);
  expect_fault("opencl-build", kCheck, words);
}

TEST(CliBackendFaults, OpenclDeviceOutOfMemory) {
  BACKEND_OR_SKIP("opencl");
  const RenderOutputs out;
  const std::vector<std::string> words = {
      "opencl: clCreateBuffer(", "failed: CL_MEM_OBJECT_ALLOCATION_FAILURE (-4)", "out of memory"};
  expect_fault("opencl-alloc", kRender + " --backend opencl" + out.args(), words);
  expect_fault("opencl-alloc", kCheck, words);
}

TEST(CliBackendFaults, OpenclDeviceLostWhileRunning) {
  BACKEND_OR_SKIP("opencl");
  const RenderOutputs out;
  // The kernel is oct_render on a GPU, oct_render_packets on a CPU device (opencl_backend.cpp).
  expect_fault(
      "opencl-lost", kRender + " --backend opencl" + out.args(),
      {"opencl: clFinish(oct_render", ") failed: CL_OUT_OF_RESOURCES (-5)", "lost or reset"});
  expect_fault("opencl-lost", kCheck, {"opencl: clFinish(oct_render", ") failed"});
}

TEST(CliBackendFaults, TraceWritesNoHitsWhenTheDeviceFails) {
  BACKEND_OR_SKIP("opencl");
  const auto rays = rays_file();
  const std::string args = "trace builtin:room --backend opencl --rays " + rays.string() +
                           " --hits " + (scratch_dir() / "h.bin").string();
  expect_fault("opencl-lost", args,
               {"opencl: clFinish(oct_trace", ") failed: CL_OUT_OF_RESOURCES"});
  expect_fault("opencl-alloc", args, {"CL_MEM_OBJECT_ALLOCATION_FAILURE"});
}

TEST(CliBackendFaults, TbbHostOutOfMemory) {
  const RenderOutputs out;
  const std::vector<std::string> words = {
      "tbb: out of host memory making the backend's resident "
      "copy of the scene"};
  expect_fault("tbb-alloc", kRender + " --backend tbb" + out.args(), words);
  expect_fault("tbb-alloc", kCheck, words);
  const auto rays = rays_file();
  expect_fault("tbb-alloc",
               "trace builtin:room --rays " + rays.string() + " --hits " +
                   (scratch_dir() / "h.bin").string(),
               words);
}

TEST(CliBackendFaults, TheHookFailsOnlyTheBackendItNames) {
  // A fault of another backend leaves TBB alone: the render writes all three outputs.
  const RenderOutputs out;
  const auto r =
      run_octrace(kRender + " --backend tbb" + out.args(), "OCTRACE_TEST_FAULT=opencl-alloc");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(slurp(out.png), "old png");
  EXPECT_TRUE(fs::exists(out.stats));
  EXPECT_TRUE(fs::exists(out.hits));
}

TEST(CliBackendFaults, AMistypedFaultIsRefused) {
  // Otherwise a typo in a test's hook would fail nothing and let the test pass for a wrong reason.
  const RenderOutputs out;
  expect_fault("opencl-oom", kRender + out.args(),
               {"OCTRACE_TEST_FAULT: 'opencl-oom' names no fault", "opencl-alloc"});
}

TEST(CliBackendFaults, CudaWithoutADevice) {
  // Real, not simulated: CI compiles CUDA and has no GPU; a build without nvcc has no CUDA at all.
  if (usable("cuda")) GTEST_SKIP() << "a CUDA device is present";
  const RenderOutputs out;
  expect_fault("", kRender + " --backend cuda" + out.args(),
               {"octrace: backend unavailable: cuda: "}, 3);
  const auto rays = rays_file();
  expect_fault("",
               "trace builtin:room --backend cuda --rays " + rays.string() + " --hits " +
                   (scratch_dir() / "h.bin").string(),
               {"octrace: backend unavailable: cuda: "}, 3);
  // check runs every usable backend and says why it leaves CUDA out.
  const auto r = run_octrace(kCheck);
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("skipping cuda: "), std::string::npos) << r.out;
}

TEST(CliBackendFaults, CudaDeviceOutOfMemoryOrLost) {
  // Runs where a GPU is (a lent machine); CI and this machine have none.
  BACKEND_OR_SKIP("cuda");
  const RenderOutputs out;
  expect_fault("cuda-alloc", kRender + " --backend cuda" + out.args(),
               {"cuda: cudaMalloc of", "cudaErrorMemoryAllocation"});
  expect_fault("cuda-lost", kRender + " --backend cuda" + out.args(),
               {"cuda: render kernel", "failed while running: cudaErrorDevicesUnavailable"});
}

}  // namespace
}  // namespace octrace
