// Conformance, written once and instantiated over every backend x layout x traversal x scene
// (DESIGN.md section 8). A backend that is not compiled in or has no device is a skip with the
// reason, never a pass. Tolerances (docs/cross-checks.md): no ray may disagree with the
// double-precision reference beyond what the reference itself cannot separate (a Tie, see
// judge_hit), ties stay under 0.5% of rays, t within 1e-4 relative.
#include <gtest/gtest.h>
#include <tbb/parallel_for.h>

#include <bit>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <numbers>
#include <random>

#include "backend_or_skip.h"
#include "octrace/error.h"
#include "octrace/image_io.h"
#include "octrace/pipeline.h"
#include "octrace/reference.h"
#include "octrace/reference_image.h"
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
         traversal_name(std::get<2>(info.param)) + "_" +
         scene_cases()[std::get<3>(info.param)].name;
}

// Scenes, rays and reference answers are shared by every backend and layout of a scene.
struct Fixture {
  Scene scene;
  Camera camera;
  FrameParams frame;
  std::vector<OctRay> rays;
  std::vector<RefHit> exact;
  RefImage image;  // the reference's whole image of `frame` with the scene's own mask
};

const Fixture* fixture_for(std::size_t scene_index) {
  static std::mutex m;
  static std::map<std::size_t, std::unique_ptr<Fixture>> cache;
  std::lock_guard<std::mutex> lock(m);
  auto& slot = cache[scene_index];
  if (!slot) {
    auto f = std::make_unique<Fixture>();
    f->scene = scene_cases()[scene_index].make();
    if (f->scene.prim_count() == 0) return nullptr;
    f->camera = f->scene.camera ? *f->scene.camera : default_camera_for(f->scene.bounds());
    f->frame = make_frame(f->camera, f->scene.lights, f->scene.background, 48, 48);
    f->rays = camera_rays(f->frame);
    const auto extra =
        test::probe_rays(f->scene, 1024, static_cast<std::uint32_t>(scene_index) + 11);
    f->rays.insert(f->rays.end(), extra.begin(), extra.end());
    const ReferenceTracer ref(f->scene);
    f->exact.resize(f->rays.size());
    tbb::parallel_for(std::size_t{0}, f->rays.size(),
                      [&](std::size_t i) { f->exact[i] = ref.closest(f->rays[i]); });
    f->image = reference_image(f->scene, f->frame,
                               RefShadeOptions{f->scene.features(), f->frame.frame.max_bounces,
                                               static_cast<double>(f->frame.frame.min_weight)});
    slot = std::move(f);
  }
  return slot.get();
}

class Conformance : public testing::TestWithParam<Param> {
 protected:
  void SetUp() override {
    const auto& [backend_name, layout, traversal, scene_index] = GetParam();
    OCT_BACKEND_OR_SKIP(backend_, backend_name)
    fx_ = fixture_for(scene_index);
    if (!fx_)
      GTEST_SKIP() << "scene " << scene_cases()[scene_index].name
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
  std::vector<HitJudgement> j(hits.size());
  tbb::parallel_for(std::size_t{0}, hits.size(), [&](std::size_t i) {
    j[i] = judge_hit_detail(ref, fx_->rays[i], hits[i], fx_->exact[i]);
  });
  std::size_t mismatches = 0, cracks = 0, ties = 0, hits_found = 0;
  for (std::size_t i = 0; i < hits.size(); ++i) {
    EXPECT_EQ(hits[i].flags & OCT_PIXEL_QUEUE_OVERFLOW, 0u) << "ray " << i;
    hits_found += hits[i].prim >= 0;
    if (j[i].verdict == HitVerdict::Tie) ++ties;
    cracks += j[i].crack;
    if (j[i].verdict == HitVerdict::Mismatch) {
      if (++mismatches <= 5)
        ADD_FAILURE() << "ray " << i << (j[i].crack ? " (crack)" : "") << ": kernel prim "
                      << hits[i].prim << " t " << hits[i].t << ", reference prim "
                      << fx_->exact[i].prim << " t " << fx_->exact[i].t;
    }
  }
  // Ties per case, for the record (the limit is below); cracks are counted among the mismatches.
  std::printf("conformance %s: %zu rays, %zu ties (%.2f%%), %zu mismatches, of them %zu cracks\n",
              scene_cases()[std::get<3>(GetParam())].name.c_str(), hits.size(), ties,
              100.0 * static_cast<double>(ties) / static_cast<double>(hits.size()), mismatches,
              cracks);
  RecordProperty("ties", static_cast<int>(ties));
  RecordProperty("cracks", static_cast<int>(cracks));
  EXPECT_EQ(mismatches, 0u);
  EXPECT_LE(ties, hits.size() / 200 + 2) << "too many rays the reference calls ties";
  EXPECT_GT(hits_found, hits.size() / 20) << "the scene is barely hit; the test would prove little";
}

// Primary rays of a frame straight from docs/camera.md, in double precision: none of the kernel's
// camera code (core/kernel/camera.h, which camera_rays() runs on the host) and none of
// make_frame's float basis. The direction is rounded to float only to fit an OctRay.
std::vector<OctRay> camera_rays_double(const Camera& cam, std::uint32_t w, std::uint32_t h) {
  const glm::dvec3 eye(cam.eye), target(cam.target), up(cam.up);
  const glm::dvec3 forward = glm::normalize(target - eye);
  const glm::dvec3 right = glm::normalize(glm::cross(forward, up));
  const glm::dvec3 trueup = glm::cross(right, forward);
  const double tan_half = std::tan(static_cast<double>(cam.fov_deg) * std::numbers::pi / 360.0);
  const double aspect = static_cast<double>(w) / static_cast<double>(h);
  std::vector<OctRay> rays;
  rays.reserve(static_cast<std::size_t>(w) * h);
  for (std::uint32_t y = 0; y < h; ++y)
    for (std::uint32_t x = 0; x < w; ++x) {
      const double sx = (2.0 * (x + 0.5) / w - 1.0) * tan_half * aspect;
      const double sy = (1.0 - 2.0 * (y + 0.5) / h) * tan_half;
      const glm::dvec3 d = glm::normalize(forward + sx * right + sy * trueup);
      rays.push_back(OctRay{float4{cam.eye.x, cam.eye.y, cam.eye.z, 0.0f},
                            float4{static_cast<float>(d.x), static_cast<float>(d.y),
                                   static_cast<float>(d.z), INFINITY}});
    }
  return rays;
}

// The rendered image against something that shares no code with any backend: the camera rays of
// docs/camera.md formed in double precision and traced by the double-precision reference. The
// kernel forms its rays in float, so its ray and the reference's differ by a few ulps of the
// direction; judge_hit absorbs that wherever the reference sees a tie (hit within its 1e-5 edge
// margin). A pixel whose two rays straddle an edge by more than that is a Mismatch here without
// being wrong; at 48x48 these scenes have none, and at most 0.2% (+1) of pixels may be such. (A
// kernel whose rays were off by a quarter pixel fails with 14% to 94% of the pixels.)
TEST_P(Conformance, RenderMatchesReferenceOfDoubleCameraRays) {
  std::vector<OctPixel> pixels;
  backend_->render(*ds_, fx_->frame, pixels);
  const std::uint32_t w = fx_->frame.frame.width, h = fx_->frame.frame.height;
  ASSERT_EQ(pixels.size(), static_cast<std::size_t>(w) * h);
  const std::vector<OctRay> rays = camera_rays_double(fx_->camera, w, h);
  const ReferenceTracer ref(fx_->scene);
  std::vector<HitVerdict> verdict(rays.size());
  tbb::parallel_for(std::size_t{0}, rays.size(),
                    [&](std::size_t i) { verdict[i] = judge_hit(ref, rays[i], pixels[i].hit); });
  std::size_t mismatches = 0, ties = 0, hits_found = 0;
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    hits_found += pixels[i].hit.prim >= 0;
    ties += verdict[i] == HitVerdict::Tie;
    if (verdict[i] == HitVerdict::Mismatch && ++mismatches <= 5) {
      const RefHit exact = ref.closest(rays[i]);
      ADD_FAILURE() << "pixel " << i % w << "," << i / w << ": rendered prim " << pixels[i].hit.prim
                    << " t " << pixels[i].hit.t << ", reference prim " << exact.prim << " t "
                    << exact.t;
    }
    // One primary ray per pixel: a constant the kernel writes today, counted where the ray is
    // traced once the kernel restructuring lands. The shadow, reflection and refraction counters
    // are checked by the effects issue, which makes those rays exist.
    EXPECT_EQ(pixels[i].rays_primary, 1u) << "pixel " << i;
    EXPECT_TRUE(std::isfinite(pixels[i].color.x) && std::isfinite(pixels[i].color.y) &&
                std::isfinite(pixels[i].color.z))
        << "pixel " << i;
  }
  RecordProperty("ties", static_cast<int>(ties));
  EXPECT_LE(mismatches, pixels.size() / 500 + 1) << "pixels disagree with the reference";
  // Shared edges make a few honest ties (12 of 2304 in the room); many would mean a kernel that
  // habitually lands on the wrong side of its edges.
  EXPECT_LE(ties, pixels.size() / 100 + 2) << "too many pixels the reference calls ties";
  EXPECT_GT(hits_found, pixels.size() / 20)
      << "the scene is barely in view; the test would prove little";
}

// Render and trace are two kernels on a device backend, so the render's hits must equal a trace of
// the same rays formed by the kernel's own camera code. On TBB both run the same host code as
// camera_rays(), which makes the comparison vacuous; RenderMatchesReferenceOfDoubleCameraRays
// covers TBB instead.
TEST_P(Conformance, RenderAgreesWithTraceOfCameraRays) {
  if (backend_->name() == "tbb")
    GTEST_SKIP() << "on tbb, render and camera_rays() + trace run the same host code";
  std::vector<OctPixel> pixels;
  backend_->render(*ds_, fx_->frame, pixels);
  const std::size_t n = static_cast<std::size_t>(fx_->frame.frame.width) * fx_->frame.frame.height;
  ASSERT_EQ(pixels.size(), n);
  std::vector<OctRay> cam(fx_->rays.begin(), fx_->rays.begin() + static_cast<std::ptrdiff_t>(n));
  std::vector<OctHit> hits;
  backend_->trace(*ds_, cam, hits);
  for (std::size_t i = 0; i < n; ++i) {
    EXPECT_EQ(pixels[i].hit.prim, hits[i].prim) << "pixel " << i;
    EXPECT_EQ(pixels[i].hit.t, hits[i].t) << "pixel " << i;
  }
}

// The whole Whitted image (docs/shading.md) against the double-precision reference's own
// implementation of the same model. Tolerance (docs/cross-checks.md): at most 0.5% of pixels off
// by more than 0.05 in a channel, and PSNR at least 40 dB. Observed at 48x48: 67 to 157 dB and no
// such pixel on every scene, backend and layout (67 dB on builtin:default, whose interpolated
// shading normals differ in float). The margin is for single pixels: a primary ray on
// a shared edge that the reference's Moller-Trumbore misses (a Tie, as in HitsMatchReference), or a
// secondary ray that grazes an edge from float origins the reference places differently; one such
// pixel in 2,304 costs the PSNR about 38 dB alone, which is why the fraction is the main test. A
// real shading defect is far outside it: shadow rays that hit their own floor plane gave 32.9 dB
// and 2.9% of pixels on builtin:default.
TEST_P(Conformance, ImageMatchesReference) {
  std::vector<OctPixel> pixels;
  backend_->render(*ds_, fx_->frame, pixels);
  ASSERT_EQ(pixels.size(), fx_->image.color.size());
  const double psnr = image_psnr_rgb(fx_->image.color, pixels);
  const double off = image_diff_fraction(fx_->image.color, pixels, 0.05);
  std::printf("image vs reference: PSNR %.1f dB, %.2f%% of pixels off by > 0.05\n", psnr,
              100.0 * off);
  EXPECT_LE(off, 0.005);
  EXPECT_GE(psnr, 40.0);
  // Ray counts are counted where the rays are traced; they follow the scene's effects.
  const RayCounts counts = count_rays(pixels);
  const std::uint64_t primary = counts.primary, shadow = counts.shadow,
                      reflection = counts.reflection, refraction = counts.refraction;
  const std::uint32_t mask = run_.prepared.info.features;
  EXPECT_EQ(primary, pixels.size());
  if (!(mask & OCT_FEATURE_SHADOWS)) EXPECT_EQ(shadow, 0u);
  if (!(mask & (OCT_FEATURE_REFLECTION | OCT_FEATURE_REFRACTION))) EXPECT_EQ(reflection, 0u);
  if (!(mask & OCT_FEATURE_REFRACTION)) EXPECT_EQ(refraction, 0u);
  // The reference's counts agree up to the grazing rays above.
  const RefRayCounts ref = fx_->image.total();
  auto near = [](std::uint64_t a, std::uint64_t b) {
    return static_cast<double>(a > b ? a - b : b - a) <=
           0.03 * static_cast<double>(std::max(a, b)) + 2;
  };
  EXPECT_TRUE(near(shadow, ref.shadow)) << shadow << " shadow rays, reference " << ref.shadow;
  EXPECT_TRUE(near(reflection, ref.reflection)) << reflection << " vs " << ref.reflection;
  EXPECT_TRUE(near(refraction, ref.refraction)) << refraction << " vs " << ref.refraction;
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

// The walk, not only its answers: a ray whose hit is TBB's bit for bit (the same primitive and
// t) visited as many nodes as it did on TBB, whose packets count each lane's nodes as the one-ray
// walk does (tests/test_backend_packets.cpp). A backend that walked cells it could skip (a lost
// early exit, a content box not tested) and still found the same hits fails here, not in the tests
// above. Nearly every ray must be such a ray, so the comparison covers the walk.
TEST_P(Conformance, SameHitVisitsTbbsNodes) {
  if (backend_->name() == "tbb") GTEST_SKIP() << "TBB is the baseline of this comparison";
  auto tbb = create_backend("tbb");
  auto tds = tbb->upload(run_.prepared);
  std::vector<OctHit> a, b;
  backend_->trace(*ds_, fx_->rays, a);
  tbb->trace(*tds, fx_->rays, b);
  ASSERT_EQ(a.size(), fx_->rays.size());
  ASSERT_EQ(b.size(), fx_->rays.size());
  std::size_t same = 0, differ = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].prim != b[i].prim ||
        std::bit_cast<std::uint32_t>(a[i].t) != std::bit_cast<std::uint32_t>(b[i].t))
      continue;
    ++same;
    if (a[i].nodes_visited != b[i].nodes_visited && ++differ <= 5)
      ADD_FAILURE() << "ray " << i << " (prim " << a[i].prim << "): " << a[i].nodes_visited
                    << " nodes on " << backend_->name() << ", " << b[i].nodes_visited << " on tbb";
  }
  EXPECT_EQ(differ, 0u) << "of " << same << " rays with TBB's hit";
  EXPECT_GE(same, a.size() - a.size() / 100) << "rays whose hit is TBB's bit for bit";
}

std::vector<std::size_t> scene_indices() {
  std::vector<std::size_t> v(scene_cases().size());
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = i;
  return v;
}

// Every backend x every layout and traversal pairing (layout_traversal_pairs) x every scene.
std::vector<Param> all_params() {
  std::vector<Param> v;
  for (const char* backend : {"tbb", "opencl", "cuda"})
    for (const auto& [layout, traversal] : layout_traversal_pairs())
      for (std::size_t scene : scene_indices()) v.emplace_back(backend, layout, traversal, scene);
  return v;
}

INSTANTIATE_TEST_SUITE_P(AllBackends, Conformance, testing::ValuesIn(all_params()), param_name);

}  // namespace
}  // namespace octrace
