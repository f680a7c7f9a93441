// Conformance, written once and instantiated over every backend x layout x traversal x scene
// (DESIGN.md section 8). A backend that is not compiled in or has no device is a skip with the
// reason, never a pass. Tolerances (docs/cross-checks.md): no ray may disagree with the
// double-precision reference beyond what the reference itself cannot separate (a Tie, see
// judge_hit), ties stay under 0.5% of rays, t within 1e-4 relative.
#include <cmath>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <random>

#include <gtest/gtest.h>
#include <tbb/parallel_for.h>

#include "octrace/error.h"
#include "octrace/image_io.h"
#include "octrace/pipeline.h"
#include "octrace/reference.h"
#include "octrace/registry.h"
#include "octrace/scenes.h"
#include "test_support.h"

namespace octrace {
namespace {

struct SceneCase {
  std::string name;
  std::function<Scene()> make;  // returns an empty scene when a model file is absent
  int max_depth;
  int max_prims;
};

Scene model_or_empty(const std::string& file) {
  auto p = test::model_path(file);
  return p.empty() ? Scene{} : load_scene(p.string());
}

const std::vector<SceneCase>& scene_cases() {
  static const std::vector<SceneCase> cases = {
      {"sphere3", [] { return load_scene("builtin:sphere:3"); }, 6, 8},
      {"points2k", [] { return load_scene("builtin:points:2000:7"); }, 6, 1},
      {"room", [] { return load_scene("builtin:room"); }, 5, 4},
      {"default", [] { return load_scene("builtin:default"); }, 6, 8},
      {"bunny_res4", [] { return model_or_empty("bun_zipper_res4.ply"); }, 6, 8},
      {"cornell", [] { return model_or_empty("CornellBox-Original.obj"); }, 5, 4},
      {"teapot", [] { return model_or_empty("teapot.obj"); }, 7, 12},
  };
  return cases;
}

using Param = std::tuple<std::string, Layout, Traversal, std::size_t>;

std::string param_name(const testing::TestParamInfo<Param>& info) {
  return std::get<0>(info.param) + "_" + layout_name(std::get<1>(info.param)) + "_" +
         traversal_name(std::get<2>(info.param)) + "_" + scene_cases()[std::get<3>(info.param)].name;
}

// Scenes, rays and reference answers are shared by every backend and layout of a scene.
struct Fixture {
  Scene scene;
  FrameParams frame;
  std::vector<OctRay> rays;
  std::vector<RefHit> exact;
};

std::vector<OctRay> probe_rays(const Scene& s, std::size_t n, std::uint32_t seed) {
  // Rays from inside and around the bounds in random directions, a quarter of them with exact
  // zero components (axis-aligned cameras make those every frame).
  const Bounds b = s.bounds();
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f), sd(-1.0f, 1.0f);
  std::vector<OctRay> rays;
  for (std::size_t i = 0; i < n; ++i) {
    glm::vec3 o = b.lo + (b.hi - b.lo) * glm::vec3(u(rng), u(rng), u(rng)) * 1.2f - (b.hi - b.lo) * 0.1f;
    glm::vec3 d(sd(rng), sd(rng), sd(rng));
    if (i % 4 == 0) d[i / 4 % 3] = (i & 8) ? -0.0f : 0.0f;
    if (d == glm::vec3(0.0f)) d.x = 1.0f;
    rays.push_back(OctRay{float4{o.x, o.y, o.z, 0.0f}, float4{d.x, d.y, d.z, INFINITY}});
  }
  return rays;
}

const Fixture* fixture_for(std::size_t scene_index) {
  static std::mutex m;
  static std::map<std::size_t, std::unique_ptr<Fixture>> cache;
  std::lock_guard<std::mutex> lock(m);
  auto& slot = cache[scene_index];
  if (!slot) {
    auto f = std::make_unique<Fixture>();
    f->scene = scene_cases()[scene_index].make();
    if (f->scene.prim_count() == 0) return nullptr;
    const Camera cam = f->scene.camera ? *f->scene.camera : default_camera_for(f->scene.bounds());
    f->frame = make_frame(cam, f->scene.lights, f->scene.background, 48, 48);
    f->rays = camera_rays(f->frame);
    const auto extra = probe_rays(f->scene, 1024, static_cast<std::uint32_t>(scene_index) + 11);
    f->rays.insert(f->rays.end(), extra.begin(), extra.end());
    const ReferenceTracer ref(f->scene);
    f->exact.resize(f->rays.size());
    tbb::parallel_for(std::size_t{0}, f->rays.size(),
                      [&](std::size_t i) { f->exact[i] = ref.closest(f->rays[i]); });
    slot = std::move(f);
  }
  return slot.get();
}

class Conformance : public testing::TestWithParam<Param> {
 protected:
  void SetUp() override {
    const auto& [backend_name, layout, traversal, scene_index] = GetParam();
    try {
      backend_ = create_backend(backend_name);
    } catch (const BackendUnavailable& e) {
      GTEST_SKIP() << "backend " << backend_name << " unavailable: " << e.what();
    }
    fx_ = fixture_for(scene_index);
    if (!fx_) GTEST_SKIP() << "scene " << scene_cases()[scene_index].name
                           << " needs a model from ../shared/models, which is absent";
    PipelineOptions o;
    o.layout = layout;
    o.traversal = traversal;
    o.octree.max_depth = scene_cases()[scene_index].max_depth;
    o.octree.max_prims_per_leaf = scene_cases()[scene_index].max_prims;
    run_ = prepare_run(fx_->scene, o);
    ds_ = backend_->upload(run_.prepared);
  }

  std::unique_ptr<Backend> backend_;
  const Fixture* fx_ = nullptr;
  PreparedRun run_;
  std::unique_ptr<DeviceScene> ds_;
};

TEST_P(Conformance, HitsMatchReference) {
  std::vector<OctHit> hits;
  backend_->trace(*ds_, fx_->rays, hits);
  ASSERT_EQ(hits.size(), fx_->rays.size());
  const ReferenceTracer ref(fx_->scene);
  std::size_t mismatches = 0, ties = 0, hits_found = 0;
  for (std::size_t i = 0; i < hits.size(); ++i) {
    EXPECT_EQ(hits[i].flags & OCT_PIXEL_QUEUE_OVERFLOW, 0u) << "ray " << i;
    hits_found += hits[i].prim >= 0;
    const HitVerdict v = judge_hit(ref, fx_->rays[i], hits[i], fx_->exact[i]);
    if (v == HitVerdict::Tie) ++ties;
    if (v == HitVerdict::Mismatch) {
      if (++mismatches <= 5)
        ADD_FAILURE() << "ray " << i << ": kernel prim " << hits[i].prim << " t " << hits[i].t
                      << ", reference prim " << fx_->exact[i].prim << " t " << fx_->exact[i].t;
    }
  }
  EXPECT_EQ(mismatches, 0u);
  EXPECT_LE(ties, hits.size() / 200 + 2) << "too many rays the reference calls ties";
  EXPECT_GT(hits_found, hits.size() / 20) << "the scene is barely hit; the test would prove little";
}

TEST_P(Conformance, RenderAgreesWithTraceOfCameraRays) {
  std::vector<OctPixel> pixels;
  backend_->render(*ds_, fx_->frame, pixels);
  const std::size_t n = static_cast<std::size_t>(fx_->frame.frame.width) * fx_->frame.frame.height;
  ASSERT_EQ(pixels.size(), n);
  std::vector<OctRay> cam(fx_->rays.begin(), fx_->rays.begin() + static_cast<std::ptrdiff_t>(n));
  std::vector<OctHit> hits;
  backend_->trace(*ds_, cam, hits);
  std::uint64_t secondary = 0;
  for (std::size_t i = 0; i < n; ++i) {
    EXPECT_EQ(pixels[i].hit.prim, hits[i].prim) << "pixel " << i;
    EXPECT_EQ(pixels[i].hit.t, hits[i].t) << "pixel " << i;
    EXPECT_EQ(pixels[i].rays_primary, 1u);
    secondary += pixels[i].rays_shadow + pixels[i].rays_reflection + pixels[i].rays_refraction;
    EXPECT_TRUE(std::isfinite(pixels[i].color.x) && std::isfinite(pixels[i].color.y) &&
                std::isfinite(pixels[i].color.z));
  }
  // No effect is implemented yet, so no secondary ray may be traced.
  EXPECT_EQ(secondary, 0u);
}

TEST_P(Conformance, MatchesTbbImage) {
  if (backend_->name() == "tbb") GTEST_SKIP() << "TBB is the baseline of this comparison";
  auto tbb = create_backend("tbb");
  auto tds = tbb->upload(run_.prepared);
  std::vector<OctPixel> a, b;
  backend_->render(*ds_, fx_->frame, a);
  tbb->render(*tds, fx_->frame, b);
  std::size_t differ = 0;
  for (std::size_t i = 0; i < a.size(); ++i) differ += a[i].hit.prim != b[i].hit.prim;
  EXPECT_LE(differ, a.size() / 10000 + 1);
  EXPECT_GE(image_psnr(a, b), 50.0);
}

std::vector<std::size_t> scene_indices() {
  std::vector<std::size_t> v(scene_cases().size());
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = i;
  return v;
}

INSTANTIATE_TEST_SUITE_P(AllBackends, Conformance,
                         testing::Combine(testing::Values("tbb", "opencl", "cuda"),
                                          testing::Values(Layout::Exhaustive, Layout::Linear, Layout::Hash),
                                          testing::Values(Traversal::Bfs),
                                          testing::ValuesIn(scene_indices())),
                         param_name);

}  // namespace
}  // namespace octrace
