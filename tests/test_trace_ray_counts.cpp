// Ray counts that are no multiple of any work-group size, on every backend and layout (issue 7:
// OpenCL left the work-group size to PoCL, which picked groups of thousands of work-items for
// 3,000 or 4,000 rays and overflowed its worker's stack). Every call must return one hit per ray,
// equal to the hit TBB, the reference backend, finds for the same ray. A backend that is not
// compiled in or has no device is a skip with the reason.
#include <gtest/gtest.h>

#include <cstring>
#include <map>
#include <memory>
#include <mutex>
#include <random>

#include "backend_or_skip.h"
#include "octrace/error.h"
#include "octrace/pipeline.h"
#include "octrace/registry.h"
#include "octrace/scenes.h"
#include "test_support.h"

namespace octrace {
namespace {

// 1 and 10,000 are the extremes; 63 and 65 straddle a 64-item group, 999 and 4097 are odd, 3000,
// 4000 and 10000 crashed PoCL. The last count shrinks again, so that buffers kept from a larger
// call are reused.
constexpr std::size_t kCounts[] = {1, 3, 7, 63, 65, 999, 3000, 4000, 4097, 10000, 65};
constexpr std::size_t kMaxRays = 10000;

// The prepared scene, the rays and TBB's hits of one layout, shared by every backend.
struct Fixture {
  PreparedRun run;
  std::vector<OctRay> rays;
  std::vector<OctHit> tbb_hits;
};

const Fixture& fixture_for(Layout layout) {
  static std::mutex m;
  static std::map<Layout, std::unique_ptr<Fixture>> cache;
  std::lock_guard<std::mutex> lock(m);
  auto& slot = cache[layout];
  if (!slot) {
    auto f = std::make_unique<Fixture>();
    // The exhaustive layout tests every primitive per ray: a small sphere keeps it fast. The tree
    // layouts get the scene of the original crash report.
    const Scene scene =
        load_scene(layout == Layout::Exhaustive ? "builtin:sphere:1" : "builtin:sphere:3");
    PipelineOptions o;
    o.layout = layout;
    f->run = prepare_run(scene, o);
    f->rays = test::probe_rays(scene, kMaxRays, 4097);
    auto tbb = create_backend("tbb");
    auto ds = tbb->upload(f->run.prepared);
    tbb->trace(*ds, f->rays, f->tbb_hits);
    slot = std::move(f);
  }
  return *slot;
}

using Param = std::tuple<std::string, Layout>;

std::string param_name(const testing::TestParamInfo<Param>& info) {
  return std::get<0>(info.param) + "_" + layout_name(std::get<1>(info.param));
}

class TraceRayCounts : public testing::TestWithParam<Param> {};

TEST_P(TraceRayCounts, EveryCountMatchesTbb) {
  const auto& [backend_name, layout] = GetParam();
  std::unique_ptr<Backend> backend;
  OCT_BACKEND_OR_SKIP(backend, backend_name)
  const Fixture& fx = fixture_for(layout);
  auto ds = backend->upload(fx.run.prepared);
  std::size_t hit_count = 0;
  for (const OctHit& h : fx.tbb_hits) hit_count += h.prim >= 0;
  ASSERT_GT(hit_count, kMaxRays / 10) << "the scene is barely hit; the test would prove little";

  for (const std::size_t n : kCounts) {
    SCOPED_TRACE(std::to_string(n) + " rays");
    const std::vector<OctRay> rays(fx.rays.begin(),
                                   fx.rays.begin() + static_cast<std::ptrdiff_t>(n));
    std::vector<OctHit> hits;
    backend->trace(*ds, rays, hits);
    ASSERT_EQ(hits.size(), n);
    std::size_t mismatches = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const OctHit& a = hits[i];
      const OctHit& b = fx.tbb_hits[i];
      // The same kernel source with the same rounding on every backend: bit-identical records.
      if (std::memcmp(&a, &b, sizeof(OctHit)) == 0) continue;
      if (++mismatches <= 5) {
        ADD_FAILURE() << "ray " << i << ": prim " << a.prim << " t " << a.t << " nodes "
                      << a.nodes_visited << " flags " << a.flags << "; TBB: prim " << b.prim
                      << " t " << b.t << " nodes " << b.nodes_visited << " flags " << b.flags;
      }
    }
    EXPECT_EQ(mismatches, 0u);
  }
}

INSTANTIATE_TEST_SUITE_P(AllBackends, TraceRayCounts,
                         testing::Combine(testing::Values("tbb", "opencl", "cuda"),
                                          testing::Values(Layout::Exhaustive, Layout::Linear,
                                                          Layout::Hash)),
                         param_name);

}  // namespace
}  // namespace octrace
