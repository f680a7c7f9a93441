// The TBB backend's run-time instruction-set choice (backends/tbb/tbb_variants.cpp): the
// sparse:ordered kernels compiled for x86-64-v3 must give the same bits as the baseline x86-64
// copies (same source, -ffp-contract=off in both; fmaf and popcount are exact either way), on lit
// frames and on ray sets, and OCTRACE_TBB_ISA=baseline must select the baseline copies.
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>

#include "backend_or_skip.h"
#include "octrace/kernel_variants.h"
#include "octrace/pipeline.h"
#include "octrace/reference.h"
#include "octrace/registry.h"
#include "octrace/scenes.h"
#include "tbb_entry.h"
#include "test_support.h"

namespace octrace {
namespace {

struct Output {
  std::vector<OctPixel> pixels;
  std::vector<OctHit> hits;
  void (*render)(const OctKernelGlobals&, const OctFrame&, OctPixel*, unsigned, unsigned,
                 int) = nullptr;
};

// One lit frame and one probe ray set of `s` on TBB with sparse:ordered, under the ISA that
// OCTRACE_TBB_ISA selects at upload (`baseline` forces x86-64; unset lets the CPU decide).
Output run_tbb(const Scene& s, bool force_baseline) {
  if (force_baseline)
    setenv("OCTRACE_TBB_ISA", "baseline", 1);
  else
    unsetenv("OCTRACE_TBB_ISA");
  std::unique_ptr<Backend> backend = create_backend("tbb");
  PipelineOptions o;
  o.layout = Layout::Sparse;
  o.traversal = Traversal::Ordered;
  const PreparedRun run = prepare_run(s, o);
  auto ds = backend->upload(run.prepared);
  Output out;
  const std::size_t chosen = choose_kernel_variant(run.prepared.info);
  out.render = tbb_kernel::variants()[chosen].render;
  const FrameParams frame = make_frame(*s.camera, s.lights, s.background, 96, 72);
  backend->render(*ds, frame, out.pixels);
  backend->trace(*ds, test::probe_rays(s, 4096, 11), out.hits);
  unsetenv("OCTRACE_TBB_ISA");
  return out;
}

void expect_same_bits(const std::string& spec) {
  const Scene s = load_scene(spec);
  const Output base = run_tbb(s, true);
  const Output wide = run_tbb(s, false);
  // The two runs really ran different copies of the kernel.
  ASSERT_NE(base.render, wide.render) << spec;
  ASSERT_EQ(base.pixels.size(), wide.pixels.size());
  std::size_t differing = 0;
  for (std::size_t i = 0; i < base.pixels.size(); ++i)
    if (std::memcmp(&base.pixels[i], &wide.pixels[i], sizeof(OctPixel)) != 0) ++differing;
  EXPECT_EQ(differing, 0u) << spec << ": pixels differ between x86-64 and x86-64-v3 kernels";
  ASSERT_EQ(base.hits.size(), wide.hits.size());
  differing = 0;
  for (std::size_t i = 0; i < base.hits.size(); ++i)
    if (std::memcmp(&base.hits[i], &wide.hits[i], sizeof(OctHit)) != 0) ++differing;
  EXPECT_EQ(differing, 0u) << spec << ": traced hits differ between x86-64 and x86-64-v3 kernels";
}

class TbbIsa : public testing::Test {
 protected:
  void SetUp() override {
    if (!tbb_kernel::wide_isa_compiled())
      GTEST_SKIP() << "built without x86-64-v3 TBB kernels (OCTRACE_TBB_WIDE_ISA=OFF)";
    unsetenv("OCTRACE_TBB_ISA");
    if (std::strcmp(tbb_kernel::isa_name(), "x86-64-v3") != 0)
      GTEST_SKIP() << "this CPU lacks x86-64-v3";
  }
};

TEST_F(TbbIsa, EnvironmentForcesBaseline) {
  setenv("OCTRACE_TBB_ISA", "baseline", 1);
  EXPECT_STREQ(tbb_kernel::isa_name(), "x86-64");
  EXPECT_NE(create_backend("tbb")->device_description().find("kernel for x86-64"),
            std::string::npos);
  unsetenv("OCTRACE_TBB_ISA");
  EXPECT_NE(create_backend("tbb")->device_description().find("kernel for x86-64-v3"),
            std::string::npos);
}

TEST_F(TbbIsa, WideKernelGivesBaselineBitsOnTriangles) { expect_same_bits("builtin:default"); }

TEST_F(TbbIsa, WideKernelGivesBaselineBitsOnPoints) { expect_same_bits("builtin:points:4000"); }

TEST_F(TbbIsa, WideKernelGivesBaselineBitsOnBunny) {
  const auto p = test::model_path("bun_zipper_res4.ply");
  if (!std::filesystem::exists(p)) GTEST_SKIP() << p << " not found";
  expect_same_bits(p.string());
}

}  // namespace
}  // namespace octrace
