// The accuracy knobs (docs/accuracy.md). Host tests of the kernel's own intersection functions
// (octrace/host_kernel.h) show what each cheaper method gets wrong on the cases it is known to
// fail, next to the robust default that does not: Moller-Trumbore against watertight on rays aimed
// at a shared edge far from the origin, the plain slab test against the widened one on rays aimed
// at a box's edges, the textbook sphere quadratic against RTG ch. 7 on a small distant sphere.
// Each failure rate is recorded (RecordProperty) and printed, not hidden. Backend tests show that
// each knob reaches the kernel: the specialised knob variant renders and traces bit for bit like
// the generic kernel with the same knob, and differently from the default. The --spp sampling is
// checked for stratification and against the reference image on every backend.
#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <set>
#include <string>

#include "backend_or_skip.h"
#include "octrace/accuracy.h"
#include "octrace/error.h"
#include "octrace/feature_mask.h"
#include "octrace/host_kernel.h"
#include "octrace/image_io.h"
#include "octrace/pipeline.h"
#include "octrace/reference_image.h"
#include "octrace/registry.h"
#include "octrace/scenes.h"

namespace octrace {
namespace {

TEST(AccuracyOptions, ParseNameAndRoundTrip) {
  EXPECT_EQ(accuracy_bits(parse_accuracy("watertight", "robust", "robust")), 0u);
  const AccuracyOptions cheap = parse_accuracy("mt", "quadratic", "plain");
  EXPECT_EQ(accuracy_bits(cheap), static_cast<std::uint32_t>(OCT_ACCURACY_ALL));
  EXPECT_EQ(accuracy_from_bits(accuracy_bits(cheap) | OCT_FEATURE_SHADOWS), cheap);
  EXPECT_STREQ(triangle_test_name(cheap.triangle), "mt");
  EXPECT_STREQ(sphere_test_name(cheap.sphere), "quadratic");
  EXPECT_STREQ(box_test_name(cheap.box), "plain");
  EXPECT_EQ(OCT_ACCURACY_ALL & OCT_FEATURE_ALL, 0u) << "accuracy bits must not overlap effects";
  EXPECT_TRUE(feature_names(OCT_ACCURACY_ALL).empty());
  for (const auto& [t, s, b, option] : {std::tuple{"woop", "robust", "robust", "--triangle"},
                                        std::tuple{"watertight", "fast", "robust", "--sphere"},
                                        std::tuple{"watertight", "robust", "", "--box"}}) {
    try {
      parse_accuracy(t, s, b);
      ADD_FAILURE() << "accepted " << t << " " << s << " " << b;
    } catch (const OptionError& e) {
      EXPECT_EQ(std::string(e.what()).rfind(std::string(option) + ":", 0), 0u) << e.what();
    }
  }
}

TEST(AccuracyOptions, OffsetAndSpp) {
  EXPECT_EQ(parse_offset("error-bound").mode, OCT_OFFSET_ERROR_BOUND);
  EXPECT_EQ(parse_offset("none").mode, OCT_OFFSET_NONE);
  EXPECT_EQ(parse_offset("epsilon").mode, OCT_OFFSET_EPSILON);
  EXPECT_EQ(parse_offset("epsilon").epsilon, 1e-3f);
  EXPECT_EQ(parse_offset("epsilon:2.5e-4").epsilon, 2.5e-4f);
  EXPECT_EQ(offset_name(parse_offset("epsilon:0.25")), "epsilon:0.25");
  for (const char* bad : {"epsilon:", "epsilon:0", "epsilon:-1", "epsilon:nan", "epsilon:inf",
                          "epsilon:1e-3x", "fixed", ""})
    EXPECT_THROW(parse_offset(bad), OptionError) << bad;
  EXPECT_NO_THROW(check_spp(1));
  EXPECT_NO_THROW(check_spp(OCT_MAX_SPP));
  EXPECT_THROW(check_spp(0), OptionError);
  EXPECT_THROW(check_spp(OCT_MAX_SPP + 1), OptionError);
}

OctRayState ray_to(glm::dvec3 from, glm::dvec3 to) {
  const glm::dvec3 d = to - from;
  return ray_setup(
      vec3_make(static_cast<float>(from.x), static_cast<float>(from.y), static_cast<float>(from.z)),
      vec3_make(static_cast<float>(d.x), static_cast<float>(d.y), static_cast<float>(d.z)), 0.0f,
      INFINITY);
}

OctVec3 v3(glm::dvec3 p) {
  return vec3_make(static_cast<float>(p.x), static_cast<float>(p.y), static_cast<float>(p.z));
}

// Rays from random eyes at random points of the shared edge of two triangles (a folded quad: the
// two triangles on either side of their diagonal) far from the origin. The fan is closed around
// the edge, so every ray meets it; a ray that hits neither triangle went through a crack.
TEST(AccuracyKnobs, MollerTrumboreCracksWhereWatertightDoesNot) {
  const glm::dvec3 off(1.0e4, -3.0e3, 7.0e3);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0), s(-1.0, 1.0);
  auto snap = [](glm::dvec3 p) { return glm::dvec3(glm::vec3(p)); };
  std::size_t n = 0, wt_cracks = 0, mt_cracks = 0;
  for (int quad = 0; quad < 50; ++quad) {
    // The diagonal a-c along x, b above it and d below, each about 0.05 from it, out of plane by
    // up to a third of that.
    const glm::dvec3 a = snap(off + glm::dvec3(-0.05, 0.01 * s(rng), 0.01 * s(rng)));
    const glm::dvec3 c = snap(off + glm::dvec3(0.05, 0.01 * s(rng), 0.01 * s(rng)));
    const glm::dvec3 b = snap(off + glm::dvec3(0.04 * s(rng), 0.05, 0.015 * s(rng)));
    const glm::dvec3 d = snap(off + glm::dvec3(0.04 * s(rng), -0.05, 0.015 * s(rng)));
    const OctVec3 fa = v3(a), fb = v3(b), fc = v3(c), fd = v3(d);
    for (int k = 0; k < 400; ++k) {
      const glm::dvec3 on_edge = a + (0.05 + 0.9 * u(rng)) * (c - a);
      // An eye on the front side, a float point, and the direction from it rounded to float.
      const glm::dvec3 eye = snap(on_edge + glm::dvec3(0.2 * s(rng), 0.2 * s(rng), 0.5 + u(rng)));
      const OctRayState r = ray_to(eye, on_edge);
      ++n;
      const bool wt =
          triangle_intersect(&r, fa, fb, fc) >= 0.0f || triangle_intersect(&r, fa, fc, fd) >= 0.0f;
      const bool mt = triangle_intersect_mt(&r, fa, fb, fc) >= 0.0f ||
                      triangle_intersect_mt(&r, fa, fc, fd) >= 0.0f;
      wt_cracks += !wt;
      mt_cracks += !mt;
    }
  }
  RecordProperty("rays", static_cast<int>(n));
  RecordProperty("watertight_cracks", static_cast<int>(wt_cracks));
  RecordProperty("mt_cracks", static_cast<int>(mt_cracks));
  std::printf(
      "shared-edge rays at 1e4: %zu; cracks: watertight %zu, Moller-Trumbore %zu (%.3f%%)\n", n,
      wt_cracks, mt_cracks, 100.0 * static_cast<double>(mt_cracks) / n);
  EXPECT_EQ(wt_cracks, 0u);
  // The failure the knob exists to show; were it 0, this test could not tell the two apart.
  EXPECT_GT(mt_cracks, 0u);
}

// Rays that graze a cube along one of its edges: each line passes through a point of the edge in
// a direction that leaves the cube on both sides, so after its float origin is rounded it either
// clips the cube by a sliver or misses it. Whether the float ray's line meets the float cube is
// decided exactly enough in double (t differences beyond 1e-12 relative; closer calls are left
// out). The widened slab test accepts every ray that meets the cube; the plain one loses some.
TEST(AccuracyKnobs, PlainSlabTestLosesGrazingRaysWidenedDoesNot) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(0.0, 1.0), s(-1.0, 1.0);
  std::size_t meet = 0, robust_lost = 0, plain_lost = 0;
  for (int box = 0; box < 40; ++box) {
    const glm::dvec3 c = glm::dvec3(glm::vec3(glm::dvec3(s(rng), s(rng), s(rng)) * 1e3));
    const double h = static_cast<float>(0.01 + u(rng));
    const float4 fbox{static_cast<float>(c.x), static_cast<float>(c.y), static_cast<float>(c.z),
                      static_cast<float>(h)};
    for (int k = 0; k < 500; ++k) {
      // The edge along axis e, at sign sa on axis a and sb on axis b.
      const int e = k % 3, a = (e + 1) % 3, b = (e + 2) % 3;
      const double sa = u(rng) < 0.5 ? -1.0 : 1.0, sb = u(rng) < 0.5 ? -1.0 : 1.0;
      glm::dvec3 p(0.0), dir(0.0);
      p[e] = s(rng) * h;
      p[a] = sa * h;
      p[b] = sb * h;
      // Outward along a, inward along b: the line touches the cube only along the edge.
      dir[a] = sa * (0.2 + u(rng));
      dir[b] = -sb * (0.2 + u(rng));
      dir[e] = s(rng);
      const glm::dvec3 eye = glm::dvec3(glm::vec3(c + p - 5.0 * h * dir));
      const OctRayState r = ray_to(eye, c + p);
      // The float ray's line against the float cube, in double.
      double t0 = 0.0, t1 = INFINITY;
      const double o[3] = {r.org.x, r.org.y, r.org.z}, d[3] = {r.dir.x, r.dir.y, r.dir.z};
      for (int ax = 0; ax < 3; ++ax) {
        // The planes as box_intersect forms them, in float.
        const float fc = ax == 0 ? fbox.x : (ax == 1 ? fbox.y : fbox.z);
        const double lo = fc - fbox.w, hi = fc + fbox.w;
        double ta = (lo - o[ax]) / d[ax], tb = (hi - o[ax]) / d[ax];
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
      }
      if (std::abs(t1 - t0) <= 1e-12 * std::abs(t1) || t1 < t0) continue;  // misses, or too close
      ++meet;
      float f0, f1;
      robust_lost += !box_intersect(fbox, &r, &f0, &f1);
      OctRayState plain = r;
      plain.far_scale = 1.0f;
      plain_lost += !box_intersect(fbox, &plain, &f0, &f1);
    }
  }
  RecordProperty("rays_meeting_the_cube", static_cast<int>(meet));
  RecordProperty("plain_lost", static_cast<int>(plain_lost));
  std::printf("grazing rays that meet the cube: %zu; lost: widened %zu, plain %zu (%.3f%%)\n", meet,
              robust_lost, plain_lost, 100.0 * static_cast<double>(plain_lost) / meet);
  ASSERT_GT(meet, 1000u) << "too few grazing rays meet the cube to prove anything";
  EXPECT_EQ(robust_lost, 0u);
  EXPECT_GT(plain_lost, 0u);
}

// The kernel's ray setup takes the slab choice from the scene's bits (integrator/trace.h).
TEST(AccuracyKnobs, BoxKnobSetsTheRaysFarScale) {
  OctKernelGlobals kg{};
  kg.info.features = OCT_FEATURE_TRIANGLES;
  const OctVec3 o = vec3_make(0, 0, 0), d = vec3_make(0, 0, 1);
  EXPECT_EQ(trace_ray_setup(&kg, o, d, 0.0f, INFINITY).far_scale, 1.0f + 2.0f * OCT_GAMMA3);
  EXPECT_GT(trace_ray_setup(&kg, o, d, 0.0f, INFINITY).far_scale, 1.0f);
  kg.info.features |= OCT_ACCURACY_BOX_PLAIN;
  EXPECT_EQ(trace_ray_setup(&kg, o, d, 0.0f, INFINITY).far_scale, 1.0f);
}

// numerics.md hard case 8: a unit sphere 1e4 away, rays whose impact parameter b is in
// (1.001, 1.2] must miss. The textbook quadratic calls many of them hits.
TEST(AccuracyKnobs, QuadraticSphereFalseHitsFarAwayRobustDoesNot) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const float4 sphere{1.0e4f, 0.0f, 0.0f, 1.0f};
  std::size_t n = 0, robust_wrong = 0, quadratic_wrong = 0;
  for (int k = 0; k < 20000; ++k) {
    const double b = 1.001 + 0.199 * u(rng);
    const double phi = 6.283185307179586 * u(rng);
    const glm::dvec3 aim(1.0e4, b * std::cos(phi), b * std::sin(phi));
    const OctRayState r = ray_to(glm::dvec3(0.0), aim);
    ++n;
    robust_wrong += sphere_intersect(&r, sphere) >= 0.0f;
    quadratic_wrong += sphere_intersect_quadratic(&r, sphere) >= 0.0f;
  }
  RecordProperty("quadratic_false_hits", static_cast<int>(quadratic_wrong));
  std::printf("far sphere, b in (1.001, 1.2]: %zu rays; false hits: robust %zu, quadratic %zu\n", n,
              robust_wrong, quadratic_wrong);
  EXPECT_EQ(robust_wrong, 0u);
  EXPECT_GT(quadratic_wrong, 0u);
}

// --spp: the samples of a pixel fall in distinct strata (one per cell of an m x m grid when spp is
// a square, one per row and per column strip otherwise), all inside the pixel, and spp 1 is the
// pixel centre bit for bit.
TEST(AccuracyKnobs, SamplesAreStratifiedInsideThePixel) {
  FrameParams fp =
      make_frame(Camera{{0, 0, 3}, {0, 0, 0}, {0, 1, 0}, 40.0f}, {}, glm::vec3(0), 37, 23);
  OctFrame& f = fp.frame;
  // The image-plane point of a direction, inverted from camera_ray_dir_at in double.
  auto plane_point = [&](OctVec3 d) {
    const glm::dvec3 dd(d.x, d.y, d.z), fw(f.forward.x, f.forward.y, f.forward.z),
        rt(f.right.x, f.right.y, f.right.z), up(f.up.x, f.up.y, f.up.z);
    const double k = glm::dot(dd, fw);
    const double sx = glm::dot(dd, rt) / k / f.scale_x, sy = glm::dot(dd, up) / k / f.scale_y;
    return glm::dvec2((sx + 1.0) * 0.5 * f.width, (1.0 - sy) * 0.5 * f.height);
  };
  apply_frame_accuracy(f, OffsetOptions{}, 1);
  for (std::uint32_t y : {0u, 11u, 22u})
    for (std::uint32_t x : {0u, 17u, 36u}) {
      const OctVec3 a = camera_sample_dir(f, x, y, 0), b = camera_ray_dir(f, x, y);
      EXPECT_EQ(std::memcmp(&a, &b, sizeof a), 0);
    }
  for (std::uint32_t spp : {4u, 16u, 8u, 7u}) {
    apply_frame_accuracy(f, OffsetOptions{}, spp);
    std::uint32_t m = 1;
    while ((m + 1) * (m + 1) <= spp) ++m;
    EXPECT_EQ(f.spp_grid, m) << "the host's stratum grid side for spp " << spp;
    const bool grid = m * m == spp;
    for (std::uint32_t y : {0u, 11u, 22u})
      for (std::uint32_t x : {0u, 17u, 36u}) {
        std::set<std::pair<int, int>> cells;
        std::set<int> rows, cols;
        for (std::uint32_t s = 0; s < spp; ++s) {
          const glm::dvec2 q = plane_point(camera_sample_dir(f, x, y, s)) - glm::dvec2(x, y);
          // Inside the pixel, up to the float rounding of the direction.
          ASSERT_GT(q.x, -1e-4);
          ASSERT_LT(q.x, 1.0 + 1e-4);
          ASSERT_GT(q.y, -1e-4);
          ASSERT_LT(q.y, 1.0 + 1e-4);
          const double n = grid ? m : spp;
          // Strata are told apart away from their borders; rounding could move a point across one
          // only within 1e-4 of a pixel, which the hash makes vanishingly unlikely at these counts.
          const int cx = static_cast<int>(q.x * n), cy = static_cast<int>(q.y * n);
          cells.insert({cx, cy});
          cols.insert(cx);
          rows.insert(cy);
        }
        if (grid) {
          EXPECT_EQ(cells.size(), spp) << "spp " << spp << " pixel " << x << "," << y;
        } else {
          EXPECT_EQ(cols.size(), spp) << "spp " << spp << " pixel " << x << "," << y;
          EXPECT_EQ(rows.size(), spp) << "spp " << spp << " pixel " << x << "," << y;
        }
      }
  }
}

// ---------------------------------------------------------------------------------------------
// Backends: each knob reaches the kernel.

struct KnobCase {
  std::string name;
  std::function<Scene()> make;
  AccuracyOptions accuracy;
  bool changes_hits;  // false where the default and the knob agree on these rays (box plain)
};

const std::vector<KnobCase>& knob_cases() {
  static const std::vector<KnobCase> c = {
      {"mesh_mt", [] { return load_scene("builtin:sphere:3"); },
       AccuracyOptions{TriangleTest::MollerTrumbore}, true},
      {"mesh_plain_box", [] { return load_scene("builtin:sphere:3"); },
       AccuracyOptions{TriangleTest::Watertight, SphereTest::Robust, BoxTest::Plain}, false},
      {"points_quadratic", [] { return load_scene("builtin:points:500:3"); },
       AccuracyOptions{TriangleTest::Watertight, SphereTest::Quadratic}, true},
      {"points_plain_box", [] { return load_scene("builtin:points:500:3"); },
       AccuracyOptions{TriangleTest::Watertight, SphereTest::Robust, BoxTest::Plain}, false},
  };
  return c;
}

using KnobParam = std::tuple<std::string, std::size_t>;

class KnobVariant : public testing::TestWithParam<KnobParam> {};

std::size_t count_differing(const void* a, const void* b, std::size_t n, std::size_t size) {
  std::size_t d = 0;
  for (std::size_t i = 0; i < n; ++i)
    d += std::memcmp(static_cast<const char*>(a) + i * size, static_cast<const char*>(b) + i * size,
                     size) != 0;
  return d;
}

TEST_P(KnobVariant, SpecialisedEqualsGenericAndDiffersFromDefault) {
  const auto& [backend_name, index] = GetParam();
  const KnobCase& c = knob_cases()[index];
  std::unique_ptr<Backend> backend;
  OCT_BACKEND_OR_SKIP(backend, backend_name)
  Scene scene = c.make();
  if (!scene.camera) scene.camera = default_camera_for(scene.bounds());
  PipelineOptions o;  // the default pairing, which has the knob variants
  o.octree.max_prims_per_leaf = scene.triangles.empty() ? 1 : 8;
  const PreparedRun robust = prepare_run(scene, o);
  o.accuracy = c.accuracy;
  const PreparedRun knob = prepare_run(scene, o);
  o.features = OCT_FEATURE_ALL;
  const PreparedRun generic = prepare_run(scene, o);
  const std::uint32_t bits = accuracy_bits(c.accuracy);
  ASSERT_EQ(knob.prepared.info.features, scene.features() | bits);
  ASSERT_NE(knob.prepared.info.features, OCT_FEATURE_ALL | bits) << "the mask must be partial";
  auto rds = backend->upload(robust.prepared);
  auto kds = backend->upload(knob.prepared);
  auto gds = backend->upload(generic.prepared);
  ASSERT_NE(kds->variant, gds->variant) << "the knob runs the generic kernel";
  ASSERT_NE(kds->variant, rds->variant);

  const FrameParams frame = make_frame(*scene.camera, scene.lights, scene.background, 64, 64);
  std::vector<OctPixel> pk, pg, pr;
  backend->render(*kds, frame, pk);
  backend->render(*gds, frame, pg);
  backend->render(*rds, frame, pr);
  EXPECT_EQ(count_differing(pk.data(), pg.data(), pk.size(), sizeof(OctPixel)), 0u)
      << kds->variant << " against " << gds->variant;
  std::vector<OctRay> rays = camera_rays(frame);
  std::vector<OctHit> hk, hg, hr;
  backend->trace(*kds, rays, hk);
  backend->trace(*gds, rays, hg);
  backend->trace(*rds, rays, hr);
  EXPECT_EQ(count_differing(hk.data(), hg.data(), hk.size(), sizeof(OctHit)), 0u);
  if (c.changes_hits)
    EXPECT_GT(count_differing(hk.data(), hr.data(), hk.size(), sizeof(OctHit)), 0u)
        << "the knob changed no hit, so the test cannot tell whether it reached the kernel";
}

INSTANTIATE_TEST_SUITE_P(AllBackends, KnobVariant,
                         testing::Combine(testing::Values("tbb", "opencl", "cuda"),
                                          testing::Range<std::size_t>(0, 4)),
                         [](const testing::TestParamInfo<KnobParam>& info) {
                           return std::get<0>(info.param) + "_" +
                                  knob_cases()[std::get<1>(info.param)].name;
                         });

// --spp N on a lit scene with shadows and a mirror: every backend's image is the reference's image
// of the same N samples per pixel (the reference draws them from the same camera code on the host).
class SamplesPerPixel : public testing::TestWithParam<std::string> {};

TEST_P(SamplesPerPixel, RenderMatchesReferenceOfTheSameSamples) {
  std::unique_ptr<Backend> backend;
  OCT_BACKEND_OR_SKIP(backend, GetParam())
  const Scene scene = load_scene("builtin:room");
  const PreparedRun run = prepare_run(scene, PipelineOptions{});
  auto ds = backend->upload(run.prepared);
  FrameParams frame = make_frame(*scene.camera, scene.lights, scene.background, 24, 24);
  std::vector<OctPixel> one, many;
  backend->render(*ds, frame, one);
  apply_frame_accuracy(frame.frame, OffsetOptions{}, 6);
  backend->render(*ds, frame, many);
  const RefImage ref = reference_image(
      scene, frame,
      RefShadeOptions{scene.features(), frame.frame.max_bounces, frame.frame.min_weight});
  EXPECT_GE(image_psnr_rgb(ref.color, many), 40.0);
  // Sample 0's hit is the one a pixel records: the ray camera_rays(frame) gives the host.
  std::vector<OctHit> first;
  backend->trace(*ds, camera_rays(frame), first);
  ASSERT_EQ(first.size(), many.size());
  std::uint64_t primary = 0, primary_one = 0;
  std::size_t hit_differs = 0;
  for (std::size_t i = 0; i < many.size(); ++i) {
    primary += many[i].rays_primary;
    primary_one += one[i].rays_primary;
    hit_differs += first[i].prim != many[i].hit.prim || first[i].t != many[i].hit.t;
  }
  EXPECT_EQ(hit_differs, 0u);
  EXPECT_EQ(primary, 6 * primary_one);
  EXPECT_NE(count_differing(one.data(), many.data(), one.size(), sizeof(OctPixel)), 0u);
}

INSTANTIATE_TEST_SUITE_P(AllBackends, SamplesPerPixel, testing::Values("tbb", "opencl", "cuda"));

}  // namespace
}  // namespace octrace
