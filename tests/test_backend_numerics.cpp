// Hard cases from the numerics survey (../shared/reference/numerics.md section 7), run through
// the octree on every backend and layout: closed-mesh cracks at large offsets (case 1), the quad
// diagonal (2), far small spheres (8), grazing sphere rays (10), exact-zero direction components
// (11), termination order across cells (13), degenerate triangles (14), invalid rays (16) and
// coincident primitives (17).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <glm/gtc/matrix_transform.hpp>
#include <memory>
#include <random>
#include <string>

#include "backend_or_skip.h"
#include "octrace/error.h"
#include "octrace/pipeline.h"
#include "octrace/reference.h"
#include "octrace/registry.h"
#include "octrace/scenes.h"
#include "test_support.h"

namespace octrace {
namespace {

using Param = test::BackendPairing;

class Numerics : public testing::TestWithParam<Param> {
 protected:
  void SetUp() override{OCT_BACKEND_OR_SKIP(backend_, std::get<0>(GetParam()))} std::unique_ptr<
      DeviceScene> upload(const Scene& s, const AccuracyOptions& accuracy = {}) {
    PipelineOptions o;
    o.accuracy = accuracy;
    o.layout = std::get<1>(GetParam());
    o.traversal = std::get<2>(GetParam());
    o.octree.max_depth = 6;
    o.octree.max_prims_per_leaf = 8;
    run_ = prepare_run(s, o);
    return backend_->upload(run_.prepared);
  }
  std::unique_ptr<Backend> backend_;
  PreparedRun run_;
};

// A cheap setting's failures on a case the default must pass, printed and recorded as a test
// property ("<name>_<label>": failures of rays), not asserted: they are what the knob costs.
void record_failures(const char* name, const std::string& label, std::size_t failed,
                     std::size_t rays) {
  std::printf("%s %s: %zu of %zu rays fail (%.3f%%)\n", name, label.c_str(), failed, rays,
              rays ? 100.0 * static_cast<double>(failed) / static_cast<double>(rays) : 0.0);
  testing::Test::RecordProperty(std::string(name) + "_" + label,
                                std::to_string(failed) + " of " + std::to_string(rays));
}

std::string offset_label(const glm::vec3& off) {
  return off == glm::vec3(0.0f) ? "in_place" : "at_" + std::to_string(static_cast<long>(off.x));
}

OctRay ray_to(const glm::vec3& o, const glm::vec3& target) {
  const glm::vec3 d = target - o;
  return OctRay{float4{o.x, o.y, o.z, 0.0f}, float4{d.x, d.y, d.z, INFINITY}};
}

// Case 1: a closed sphere of radius 2 far from the origin; rays from points near its centre aimed
// exactly at vertices and edge midpoints, where a non-watertight test lets rays through the
// cracks between neighbouring triangles. Every ray starts inside, so every ray must hit. The
// Moller-Trumbore setting's misses on the same rays are recorded (mt_misses_*).
TEST_P(Numerics, ClosedMeshHasNoCracksAtLargeOffsets) {
  const glm::vec3 offsets[] = {glm::vec3(0.0f), glm::vec3(1e3f, 370.0f, -610.0f),
                               glm::vec3(148376.0f, 1234.0f, -223423.0f)};
  for (const glm::vec3& off : offsets) {
    Scene unit = make_subdivided_sphere(3);
    Scene s;
    s.materials.push_back(Material{});
    s.append(unit, glm::scale(glm::translate(glm::mat4(1.0f), off), glm::vec3(2.0f)), 0u);
    auto ds = upload(s);
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(-0.8f, 0.8f);
    std::vector<OctRay> rays;
    for (const Triangle& t : s.triangles) {
      const glm::vec3 o = off + glm::vec3(u(rng), u(rng), u(rng));
      const glm::vec3 a = s.vertices[t.v[0]], b = s.vertices[t.v[1]], c = s.vertices[t.v[2]];
      rays.push_back(ray_to(o, a));
      rays.push_back(ray_to(o, 0.5f * (a + b)));
      rays.push_back(ray_to(o, 0.5f * (b + c)));
    }
    std::vector<OctHit> hits;
    backend_->trace(*ds, rays, hits);
    std::size_t misses = 0;
    for (const OctHit& h : hits) misses += h.prim < 0;
    EXPECT_EQ(misses, 0u) << "offset (" << off.x << ", " << off.y << ", " << off.z << "), "
                          << rays.size() << " rays";
    auto mt = upload(s, AccuracyOptions{TriangleTest::MollerTrumbore});
    backend_->trace(*mt, rays, hits);
    std::size_t mt_misses = 0;
    for (const OctHit& h : hits) mt_misses += h.prim < 0;
    record_failures("mt_misses", offset_label(off), mt_misses, rays.size());
  }
}

// Case 16: rays that can hit nothing are misses, cost no traversal and produce no NaN.
TEST_P(Numerics, InvalidRaysMissWithoutTraversal) {
  auto ds = upload(load_scene("builtin:sphere:2"));
  const float nan = std::nanf("");
  const std::vector<OctRay> rays = {
      {float4{nan, 0, 5, 0}, float4{0, 0, -1, INFINITY}},       // NaN origin
      {float4{0, 0, 5, 0}, float4{0, nan, -1, INFINITY}},       // NaN direction
      {float4{0, 0, 5, 0}, float4{0, 0, 0, INFINITY}},          // zero direction
      {float4{0, 0, 5, 2}, float4{0, 0, -1, 1}},                // tmin > tmax
      {float4{0, 0, 5, 0}, float4{0, 0, -1, nan}},              // NaN tmax
      {float4{INFINITY, 0, 5, 0}, float4{0, 0, -1, INFINITY}},  // infinite origin
      {float4{0, 0, 5, 0}, float4{0, 0, -1, INFINITY}},         // a valid ray, for contrast
  };
  std::vector<OctHit> hits;
  backend_->trace(*ds, rays, hits);
  ASSERT_EQ(hits.size(), rays.size());
  for (std::size_t i = 0; i + 1 < rays.size(); ++i) {
    EXPECT_EQ(hits[i].prim, -1) << "ray " << i;
    EXPECT_EQ(hits[i].nodes_visited, 0u) << "ray " << i;
  }
  EXPECT_GE(hits.back().prim, 0);
}

// Case 11: rays with exact +-0 direction components, from origins on the octree's split planes
// (the room's walls and the cube's mid-planes), agree with the reference.
TEST_P(Numerics, ZeroDirectionComponentsFromSplitPlanes) {
  const Scene s = load_scene("builtin:room");
  auto ds = upload(s);
  const float4 root = run_.prepared.info.root_box;
  std::vector<OctRay> rays;
  const float planes[] = {root.x, root.x - 0.5f * root.w, root.x + 0.5f * root.w};
  for (float px : planes)
    for (float py : {root.y, root.y + 0.25f * root.w})
      for (int axis = 0; axis < 3; ++axis)
        for (float sign : {1.0f, -1.0f, 0.0f}) {
          glm::vec3 d(0.0f);
          d[axis] = sign == 0.0f ? -0.0f : sign;
          d[(axis + 1) % 3] = sign == 0.0f ? 1.0f : -0.0f;
          rays.push_back(OctRay{float4{px, py, root.z, 0.0f}, float4{d.x, d.y, d.z, INFINITY}});
        }
  std::vector<OctHit> hits;
  backend_->trace(*ds, rays, hits);
  const ReferenceTracer ref(s);
  for (std::size_t i = 0; i < rays.size(); ++i) {
    EXPECT_FALSE(std::isnan(hits[i].t)) << "ray " << i;
    EXPECT_NE(judge_hit(ref, rays[i], hits[i]), HitVerdict::Mismatch)
        << "ray " << i << ": prim " << hits[i].prim << " t " << hits[i].t;
  }
}

// A scene of bare triangles (one material) from float corners.
Scene triangles_scene(const std::vector<std::array<glm::vec3, 3>>& tris) {
  Scene s;
  s.materials.push_back(Material{});
  for (const auto& t : tris) {
    const auto a = static_cast<std::uint32_t>(s.vertices.size());
    for (const glm::vec3& v : t) s.vertices.push_back(v);
    s.triangles.push_back(Triangle{{a, a + 1, a + 2}, 0});
  }
  s.validate();
  return s;
}

// Case 2: a quad split along its diagonal x = y, in place and far away; rays through points of the
// diagonal from a fixed eye must hit one of the two triangles at the reference's t. The
// Moller-Trumbore setting's misses are recorded (mt_misses_*).
TEST_P(Numerics, QuadDiagonalRaysHitAtTheRightDistance) {
  for (const glm::vec3 off : {glm::vec3(0.0f), glm::vec3(1.0e3f, 370.0f, -610.0f),
                              glm::vec3(148376.0f, 1234.0f, -223423.0f)}) {
    const glm::vec3 a = off, b = off + glm::vec3(2, 0, 0), c = off + glm::vec3(2, 2, 0),
                    d = off + glm::vec3(0, 2, 0);
    const Scene s = triangles_scene({{a, b, c}, {a, c, d}});
    auto ds = upload(s);
    std::mt19937 rng(2);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    const glm::vec3 eye = off + glm::vec3(0.3f, 1.7f, 11.0f);
    std::vector<OctRay> rays;
    while (rays.size() < 1000) {
      const float k = 2.0f * u(rng);
      const glm::vec3 target = off + glm::vec3(k, k, 0.0f);
      // At 1.5e5 floats are 0.016 apart, so a k near 0 or 2 rounds the target onto the quad's
      // outer edges or corners, where a miss is as right as a hit; the case is the diagonal.
      if (!(target.x > a.x && target.y > a.y && target.x < c.x && target.y < c.y)) continue;
      rays.push_back(ray_to(eye, target));
    }
    std::vector<OctHit> hits;
    backend_->trace(*ds, rays, hits);
    const ReferenceTracer ref(s);
    std::size_t missed = 0;
    for (std::size_t i = 0; i < rays.size(); ++i) {
      const double t = ref.prim_hit(rays[i], 0, 1e-6) < INFINITY ? ref.prim_hit(rays[i], 0, 1e-6)
                                                                 : ref.prim_hit(rays[i], 1, 1e-6);
      if (hits[i].prim < 0) {
        ++missed;
        continue;
      }
      EXPECT_NEAR(hits[i].t, t, 1e-5 * t) << "offset " << off.x << " ray " << i;
    }
    EXPECT_EQ(missed, 0u) << "offset " << off.x << ": rays through the diagonal went through";
    auto mt = upload(s, AccuracyOptions{TriangleTest::MollerTrumbore});
    backend_->trace(*mt, rays, hits);
    std::size_t mt_missed = 0;
    for (const OctHit& h : hits) mt_missed += h.prim < 0;
    record_failures("mt_misses", offset_label(off), mt_missed, rays.size());
  }
}

// Case 8: a unit sphere D away (D = 10 ... 1e5), rays from the origin with impact parameter b in
// [0, 1.2]: hit exactly when b < 1 (away from |b - 1| <= 1e-3), at t within 4 float ulps of the
// exact distance. The textbook quadratic's misclassifications are recorded (quadratic_wrong_*).
TEST_P(Numerics, FarSmallSphereIsNeverMisclassified) {
  for (float dist : {10.0f, 1e2f, 1e3f, 1e4f, 1e5f}) {
    Scene s;
    s.materials.push_back(Material{});
    s.spheres.push_back(Sphere{{dist, 0.0f, 0.0f}, 1.0f, 0});
    s.validate();
    auto ds = upload(s);
    std::mt19937 rng(8);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<OctRay> rays;
    std::vector<double> bs;
    for (int i = 0; i < 2000; ++i) {
      const double b = 1.2 * u(rng), phi = 6.283185307179586 * u(rng);
      bs.push_back(b);
      rays.push_back(ray_to(glm::vec3(0.0f),
                            glm::vec3(glm::dvec3(dist, b * std::cos(phi), b * std::sin(phi)))));
    }
    std::vector<OctHit> hits;
    backend_->trace(*ds, rays, hits);
    const ReferenceTracer ref(s);
    std::size_t wrong = 0, far_t = 0;
    for (std::size_t i = 0; i < rays.size(); ++i) {
      ASSERT_FALSE(std::isnan(hits[i].t));
      const double exact = ref.prim_hit(rays[i], 0, 0.0);
      // The float ray's own impact parameter decides, not the b it was aimed with.
      const bool should = std::isfinite(exact);
      if (std::abs(bs[i] - 1.0) <= 1e-3) continue;
      if ((hits[i].prim >= 0) != should) {
        ++wrong;
        continue;
      }
      if (should &&
          std::abs(hits[i].t - exact) > 4.0 * std::nextafter(static_cast<float>(exact), INFINITY) -
                                            4.0 * static_cast<float>(exact))
        ++far_t;
    }
    EXPECT_EQ(wrong, 0u) << "D = " << dist;
    EXPECT_EQ(far_t, 0u) << "D = " << dist << ": hits more than 4 ulps from the exact t";
    auto quad = upload(s, AccuracyOptions{TriangleTest::Watertight, SphereTest::Quadratic});
    backend_->trace(*quad, rays, hits);
    std::size_t quad_wrong = 0, judged = 0;
    for (std::size_t i = 0; i < rays.size(); ++i) {
      if (std::abs(bs[i] - 1.0) <= 1e-3) continue;
      ++judged;
      quad_wrong += (hits[i].prim >= 0) != std::isfinite(ref.prim_hit(rays[i], 0, 0.0));
    }
    record_failures("quadratic_wrong", "D_" + std::to_string(static_cast<long>(dist)), quad_wrong,
                    judged);
  }
}

// Case 10: rays grazing a sphere, impact parameter r (1 +- k 1e-7): no NaN; a hit lies on the
// sphere within 1e-5 of its radius (a grazing ray's t is ill-conditioned, so the point, not t, is
// what can be checked), and a miss is only allowed where the sphere shrunk by 1e-5 is missed too.
TEST_P(Numerics, GrazingSphereRaysAreDecidedWithoutNaN) {
  Scene s;
  s.materials.push_back(Material{});
  s.spheres.push_back(Sphere{{0.0f, 0.0f, 0.0f}, 1.0f, 0});
  s.spheres.push_back(Sphere{{5.0e3f, 2.0e3f, -1.0e3f}, 3.0f, 0});
  s.validate();
  auto ds = upload(s);
  std::vector<OctRay> rays;
  for (const Sphere& sp : s.spheres)
    for (int k = -20; k <= 20; ++k)
      for (int j = 0; j < 8; ++j) {
        const double b = sp.radius * (1.0 + k * 1e-7), phi = 0.785398 * j;
        const glm::dvec3 c(sp.centre);
        const glm::dvec3 o =
            c + glm::dvec3(b * std::cos(phi), b * std::sin(phi), -10.0 * sp.radius);
        rays.push_back(OctRay{
            float4{static_cast<float>(o.x), static_cast<float>(o.y), static_cast<float>(o.z), 0.0f},
            float4{0.0f, 0.0f, 1.0f, INFINITY}});
      }
  std::vector<OctHit> hits;
  backend_->trace(*ds, rays, hits);
  const ReferenceTracer ref(s);
  std::size_t hit_count = 0;
  for (std::size_t i = 0; i < rays.size(); ++i) {
    ASSERT_FALSE(std::isnan(hits[i].t)) << "ray " << i;
    const auto which = static_cast<std::int32_t>(i / (41 * 8));
    const Sphere& sp = s.spheres[static_cast<std::size_t>(which)];
    if (hits[i].prim < 0) {
      EXPECT_FALSE(std::isfinite(ref.prim_hit(rays[i], which, -1e-5)))
          << "ray " << i << " misses a sphere it clearly crosses";
      continue;
    }
    ++hit_count;
    const glm::dvec3 p = glm::dvec3(rays[i].org_tmin.x, rays[i].org_tmin.y, rays[i].org_tmin.z) +
                         static_cast<double>(hits[i].t) * glm::dvec3(0.0, 0.0, 1.0);
    EXPECT_NEAR(glm::length(p - glm::dvec3(sp.centre)), sp.radius, 1e-5 * sp.radius)
        << "ray " << i << " hits off the sphere";
  }
  // Both outcomes occur, so both checks above were exercised.
  EXPECT_GT(hit_count, 0u);
  EXPECT_LT(hit_count, rays.size());
}

// Case 13: long triangles across many cells, and a closer small triangle in a cell the ray enters
// later: the closest hit is the small one, whatever cell found the long one first.
TEST_P(Numerics, ClosestHitIsFoundAcrossCells) {
  std::vector<std::array<glm::vec3, 3>> tris;
  // Long slanted triangles spanning the scene from x = -8 to 8, at z from 1 to 3.
  for (int i = 0; i < 12; ++i) {
    const float y = -3.0f + 0.5f * i;
    tris.push_back({glm::vec3(-8, y, 3.0f), glm::vec3(8, y, 1.0f), glm::vec3(8, y + 0.45f, 1.0f)});
  }
  // Small triangles in front of them (smaller z, the rays travel +z), near x = 6.
  for (int i = 0; i < 12; ++i) {
    const float y = -3.0f + 0.5f * i;
    tris.push_back(
        {glm::vec3(5.5f, y, 0.5f), glm::vec3(6.5f, y, 0.5f), glm::vec3(6.0f, y + 0.45f, 0.5f)});
  }
  const Scene s = triangles_scene(tris);
  auto ds = upload(s);
  std::vector<OctRay> rays;
  std::mt19937 rng(13);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (int i = 0; i < 3000; ++i) {
    // From the far left, slanted to the right, so the ray crosses the long triangles' cells first.
    const glm::vec3 target(5.5f + u(rng), -3.0f + 6.0f * u(rng), 0.5f);
    rays.push_back(ray_to(glm::vec3(-7.0f, target.y, -2.0f),
                          target + (target - glm::vec3(-7.0f, target.y, -2.0f))));
  }
  std::vector<OctHit> hits;
  backend_->trace(*ds, rays, hits);
  const ReferenceTracer ref(s);
  std::size_t small_hits = 0;
  for (std::size_t i = 0; i < rays.size(); ++i) {
    const RefHit e = ref.closest(rays[i]);
    small_hits += e.prim >= 12;
    EXPECT_NE(judge_hit(ref, rays[i], hits[i], e), HitVerdict::Mismatch)
        << "ray " << i << ": prim " << hits[i].prim << " t " << hits[i].t << ", reference "
        << e.prim << " t " << e.t;
  }
  EXPECT_GT(small_hits, rays.size() / 10) << "the case needs rays whose closest hit is small";
}

// Case 14: zero-area triangles (collinear corners, repeated corners) are never hit, needles of
// aspect 1e7 are hit through their insides, and no hit has a NaN distance.
TEST_P(Numerics, DegenerateTrianglesNeverHitNeedlesAlwaysHit) {
  std::vector<std::array<glm::vec3, 3>> tris;
  for (int i = 0; i < 8; ++i) {
    const float x = static_cast<float>(i);
    tris.push_back({glm::vec3(x, 1, 0), glm::vec3(x + 0.5f, 1.5f, 0), glm::vec3(x + 1, 2, 0)});
    tris.push_back({glm::vec3(x, 3, 0), glm::vec3(x, 3, 0), glm::vec3(x + 1, 4, 0)});
  }
  const std::size_t degenerate = tris.size();
  // Needles 1 long and 1e-7 wide (aspect 1e7), near y = 0 where floats resolve that width.
  for (int i = 0; i < 8; ++i) {
    const float x = static_cast<float>(i);
    tris.push_back({glm::vec3(x, 0, 0), glm::vec3(x + 1, 0, 0), glm::vec3(x + 0.5f, 1e-7f, 0)});
  }
  const Scene s = triangles_scene(tris);
  auto ds = upload(s);
  // Straight down through 16 points of each triangle's inside (for a degenerate one, of the
  // segment it collapses to): for a needle, at half its height at 16 points along it.
  std::vector<OctRay> rays;
  for (std::size_t t = 0; t < tris.size(); ++t)
    for (int k = 0; k < 16; ++k) {
      const float q = (k + 0.5f) / 16.0f;
      const glm::vec3 base = tris[t][0] + q * (tris[t][1] - tris[t][0]);
      const float h = t >= degenerate ? 0.5e-7f * (1.0f - std::abs(q - 0.5f) * 2.0f) : 0.0f;
      rays.push_back(
          OctRay{float4{base.x, base.y + h, 5.0f, 0.0f}, float4{0.0f, 0.0f, -1.0f, INFINITY}});
    }
  std::vector<OctHit> hits;
  backend_->trace(*ds, rays, hits);
  std::size_t needle_missed = 0;
  for (std::size_t i = 0; i < rays.size(); ++i) {
    EXPECT_FALSE(std::isnan(hits[i].t));
    const std::size_t aimed = i / 16;
    if (hits[i].prim >= 0) EXPECT_GE(static_cast<std::size_t>(hits[i].prim), degenerate);
    needle_missed += aimed >= degenerate && hits[i].prim < 0;
  }
  EXPECT_EQ(needle_missed, 0u) << "rays through a needle's inside missed it";
}

// Case 17: many identical primitives never separate: the build stops at the depth limit with
// bounded memory, and every backend returns the lowest id.
TEST_P(Numerics, CoincidentPrimitivesGiveTheLowestId) {
  for (bool spheres : {false, true}) {
    Scene s;
    s.materials.push_back(Material{});
    const int n = spheres ? 20000 : 10000;
    if (spheres) {
      for (int i = 0; i < n; ++i) s.spheres.push_back(Sphere{{0.5f, 0.5f, 0.5f}, 0.25f, 0});
    } else {
      s.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
      for (int i = 0; i < n; ++i) s.triangles.push_back(Triangle{{0, 1, 2}, 0});
    }
    s.validate();
    auto ds = upload(s);
    // Bounded memory: splitting never separates them, so the builder must stop splitting instead
    // of filling every cell they touch down to the depth limit.
    EXPECT_LE(run_.prepared.layout_stats.leaf_refs, 64u * static_cast<std::uint64_t>(n))
        << (spheres ? "spheres" : "triangles");
    std::vector<OctRay> rays;
    for (int i = 0; i < 64; ++i) {
      const glm::vec3 p = spheres ? glm::vec3(0.35f + 0.005f * i, 0.5f, 3.0f)
                                  : glm::vec3(0.05f + 0.006f * i, 0.2f + 0.004f * i, 3.0f);
      rays.push_back(ray_to(p, glm::vec3(p.x, p.y, 0.0f)));
    }
    std::vector<OctHit> hits;
    backend_->trace(*ds, rays, hits);
    for (std::size_t i = 0; i < rays.size(); ++i)
      EXPECT_EQ(hits[i].prim, 0) << (spheres ? "spheres" : "triangles") << " ray " << i;
  }
}

INSTANTIATE_TEST_SUITE_P(AllBackends, Numerics, testing::ValuesIn(test::every_backend_pairing()),
                         test::backend_pairing_name);

}  // namespace
}  // namespace octrace
