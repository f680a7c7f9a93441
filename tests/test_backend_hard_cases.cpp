// Hard cases of the numerics survey (../shared/reference/numerics.md section 7) that concern shadow
// rays and the octree's cells, on every backend and through every layout and traversal: shadow
// rays through the shared edges and the centre vertex of a 2x2 quad sheet (case 4, the any-hit
// path of the binary shadow model), a thin gap between a floor and a slab (6), the far end of a
// shadow ray at a light lying on a surface, with an occluder at 0.999 of the way (7), and geometry
// lying in the octree's split planes (12). Garbage input on the programmatic path (15) is tested
// at the end.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <random>
#include <string>

#include "backend_or_skip.h"
#include "octrace/error.h"
#include "octrace/host_kernel.h"
#include "octrace/pipeline.h"
#include "octrace/reference.h"
#include "octrace/registry.h"
#include "octrace/scenes.h"
#include "test_support.h"

namespace octrace {
namespace {

using Param = test::BackendPairing;

class HardCases : public testing::TestWithParam<Param> {
 protected:
  void SetUp() override{OCT_BACKEND_OR_SKIP(backend_, std::get<0>(GetParam()))} std::unique_ptr<
      DeviceScene> upload(const Scene& s, int max_prims_per_leaf = 4,
                          const AccuracyOptions& accuracy = {}) {
    PipelineOptions o;
    o.accuracy = accuracy;
    o.layout = std::get<1>(GetParam());
    o.traversal = std::get<2>(GetParam());
    o.octree.max_depth = 6;
    o.octree.max_prims_per_leaf = max_prims_per_leaf;
    run_ = prepare_run(s, o);
    return backend_->upload(run_.prepared);
  }
  std::unique_ptr<Backend> backend_;
  PreparedRun run_;
};

// A quad a-b-c-d (counter-clockwise seen from the side it faces) as two triangles.
void add_quad(Scene& s, glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 d, std::uint32_t m) {
  const auto i = static_cast<std::uint32_t>(s.vertices.size());
  s.vertices.insert(s.vertices.end(), {a, b, c, d});
  s.triangles.push_back(Triangle{{i, i + 1, i + 2}, m});
  s.triangles.push_back(Triangle{{i, i + 2, i + 3}, m});
}

// A matte material without a specular term, so that a lit pixel is ambient + diffuse * cos.
Material matte() {
  Material m;
  m.specular = glm::vec3(0.0f);
  return m;
}

OctVec3 v3(const float4& v) { return vec3_make(v.x, v.y, v.z); }

// Case 4. The kernel's shadows are binary (docs/shading.md: a light is blocked or not; there is no
// transmissive shadow material), so a duplicate any-hit at a shared edge cannot change a
// transmittance. What the any-hit path must get right there is the occluder itself: a shadow ray
// through a shared edge or the shared centre vertex of a 2x2 quad sheet is blocked (no crack lets
// the light through), it is one traced ray, and the any-hit and closest-hit queries agree. The
// camera sits under the sheet looking at the floor; the pixels on the image's centre row, column
// and diagonals send their shadow rays through the sheet's edges (the host kernel's own origins
// show how many cross within 1e-6 of an edge line). The Moller-Trumbore setting's leaks, shadow
// rays that get through the sheet, are printed and recorded (mt_leaks), not asserted.
TEST_P(HardCases, ShadowRaysThroughSharedEdgesAreBlocked) {
  Scene s;
  s.materials = {matte()};
  add_quad(s, {-4, -4, 0}, {4, -4, 0}, {4, 4, 0}, {-4, 4, 0}, 0);  // floor, prims 0 and 1
  const auto c0 = static_cast<std::uint32_t>(s.vertices.size());
  for (int j = -1; j <= 1; ++j)
    for (int i = -1; i <= 1; ++i) s.vertices.emplace_back(i, j, 1.0f);
  auto at = [&](int i, int j) { return c0 + static_cast<std::uint32_t>((j + 1) * 3 + (i + 1)); };
  // Each quad split along its diagonal through the centre vertex (0, 0, 1), which 8 triangles
  // share.
  for (int qi : {-1, 0})
    for (int qj : {-1, 0}) {
      const std::uint32_t a = at(qi, qj), b = at(qi + 1, qj), c = at(qi + 1, qj + 1),
                          d = at(qi, qj + 1);
      const bool diag_ac = (qi == 0) == (qj == 0);  // the diagonal a-c runs through the centre
      if (diag_ac) {
        s.triangles.push_back(Triangle{{a, b, c}, 0});
        s.triangles.push_back(Triangle{{a, c, d}, 0});
      } else {
        s.triangles.push_back(Triangle{{a, b, d}, 0});
        s.triangles.push_back(Triangle{{b, c, d}, 0});
      }
    }
  s.lights.push_back(PointLight{{0.0f, 0.0f, 3.0f}, glm::vec3(1.0f)});
  s.validate();
  auto ds = upload(s);
  const Camera cam{{0.0f, 0.0f, 0.5f}, {0.0f, 0.0f, 0.0f}, {0.0f, 1.0f, 0.0f}, 90.0f};
  FrameParams frame = make_frame(cam, s.lights, glm::vec3(0.0f), 33, 33);
  std::vector<OctPixel> any, closest;
  backend_->render(*ds, frame, any);
  frame.frame.shadow_query = OCT_SHADOW_QUERY_CLOSEST_HIT;
  backend_->render(*ds, frame, closest);
  const float ambient = s.materials[0].ambient.x;
  std::size_t lit = 0, not_floor = 0;
  for (std::size_t i = 0; i < any.size(); ++i) {
    if (any[i].hit.prim < 0 || any[i].hit.prim > 1) {
      ++not_floor;
      continue;
    }
    lit += any[i].color.x != ambient || closest[i].color.x != ambient;
    EXPECT_EQ(any[i].rays_shadow, 1u) << "pixel " << i;
    EXPECT_EQ(closest[i].rays_shadow, 1u) << "pixel " << i;
  }
  EXPECT_EQ(not_floor, 0u) << "camera rays that do not find the floor";
  EXPECT_EQ(lit, 0u) << "shadow rays got through the sheet";
  // How many of those shadow rays cross the sheet on an edge, by the kernel's own origins.
  const OctLight light = frame.lights[0];
  const OctKernelGlobals kg = host_kernel_globals(run_.prepared, &light);
  std::size_t on_edge = 0, on_vertex = 0;
  for (const OctRay& r : camera_rays(frame)) {
    std::uint32_t n = 0;
    const OctHitState h = trace_closest(&kg, v3(r.org_tmin), v3(r.dir_tmax), 0.0f, INFINITY, &n);
    const OctSurface surf = surface_at(&kg, v3(r.org_tmin), v3(r.dir_tmax), h.prim, h.t);
    const OctVec3 lp = vec3_from_float4(light.position);
    const OctVec3 org = spawn_origin(OCT_OFFSET_ERROR_BOUND, &surf, vec3_sub(lp, surf.p));
    const glm::dvec3 o(org.x, org.y, org.z), d = glm::dvec3(lp.x, lp.y, lp.z) - o;
    const glm::dvec3 q = o + d * ((1.0 - o.z) / d.z);
    const bool e = std::abs(q.x) < 1e-6 || std::abs(q.y) < 1e-6 ||
                   std::abs(std::abs(q.x) - std::abs(q.y)) < 1e-6;
    on_edge += e;
    on_vertex += std::abs(q.x) < 1e-6 && std::abs(q.y) < 1e-6;
  }
  RecordProperty("shadow_rays_on_edges", static_cast<int>(on_edge));
  EXPECT_GE(on_edge, 4u * 32u) << "too few shadow rays cross an edge to test anything";
  EXPECT_GE(on_vertex, 1u) << "no shadow ray crosses the centre vertex";
  {
    auto mt = upload(s, 4, AccuracyOptions{TriangleTest::MollerTrumbore});
    frame.frame.shadow_query = OCT_SHADOW_QUERY_ANY_HIT;
    std::vector<OctPixel> mt_px;
    backend_->render(*mt, frame, mt_px);
    std::size_t leaks = 0, floor = 0;
    for (const OctPixel& p : mt_px) {
      if (p.hit.prim < 0 || p.hit.prim > 1) continue;
      ++floor;
      leaks += p.color.x != ambient;
    }
    std::printf("--triangle mt: %zu of %zu shadow rays through the sheet got through\n", leaks,
                floor);
    RecordProperty("mt_leaks", std::to_string(leaks) + " of " + std::to_string(floor));
  }
}

// Case 6: a floor and a parallel slab above it, the gap h in {1e-2, 1e-4, 1e-6} (scene size 1),
// at the origin and 1e4 away, the light above. A shadow ray leaving the floor under the slab from
// the kernel's error-bounded origin (computed by the host kernel, as every backend computes it)
// must hit the slab's underside: not the floor again (acne), not nothing (a leak through the gap
// because the origin jumped it). The property is held wherever h exceeds the offset the origin
// took; where it does not, the leaks are counted and printed.
TEST_P(HardCases, ThinGapIsShadowedWhenItExceedsTheOffset) {
  for (const float far : {0.0f, 1e4f})
    for (const float h : {1e-2f, 1e-4f, 1e-6f}) {
      SCOPED_TRACE("T " + std::to_string(far) + " h " + std::to_string(h));
      const glm::vec3 off = far * glm::vec3(1.0f, -0.3f, 0.7f);
      Scene s;
      s.materials = {matte()};
      add_quad(s, off + glm::vec3(-1, -1, 0), off + glm::vec3(1, -1, 0), off + glm::vec3(1, 1, 0),
               off + glm::vec3(-1, 1, 0), 0);
      s.append(make_box(off + glm::vec3(-0.5f, -0.5f, h), off + glm::vec3(0.5f, 0.5f, h + 0.1f)),
               glm::mat4(1.0f), 0u);
      const glm::vec3 lpos = off + glm::vec3(0.1f, 0.2f, 10.0f);
      s.lights.push_back(PointLight{lpos, glm::vec3(1.0f)});
      s.validate();
      auto ds = upload(s);
      const OctLight no_light{};
      const OctKernelGlobals kg = host_kernel_globals(run_.prepared, &no_light);
      std::vector<OctRay> rays;
      std::vector<float> offsets;
      for (int j = 0; j < 24; ++j)
        for (int i = 0; i < 24; ++i) {
          // Floor points under the slab, away from its rim: the light's ray leaves through the
          // slab's bottom face.
          const glm::vec3 p =
              off + glm::vec3(-0.4f + 0.8f * i / 23.0f, -0.4f + 0.8f * j / 23.0f, 0.0f);
          const OctVec3 o = vec3_make(p.x, p.y, p.z - 1.0f), d = vec3_make(0.0f, 0.0f, 1.0f);
          std::uint32_t n = 0;
          const OctHitState hit = trace_closest(&kg, o, d, 0.0f, INFINITY, &n);
          ASSERT_LE(hit.prim, 1) << "the ray from below must find the floor";
          const OctSurface surf = surface_at(&kg, o, d, hit.prim, hit.t);
          const OctVec3 lp = vec3_make(lpos.x, lpos.y, lpos.z);
          const OctVec3 org = spawn_origin(OCT_OFFSET_ERROR_BOUND, &surf, vec3_sub(lp, surf.p));
          const OctVec3 to = vec3_sub(lp, org);
          rays.push_back(OctRay{float4{org.x, org.y, org.z, 0.0f}, float4{to.x, to.y, to.z, 1.0f}});
          offsets.push_back(std::abs(org.z - surf.p.z));
        }
      std::vector<OctHit> hits;
      backend_->trace(*ds, rays, hits);
      std::size_t held = 0, leaks = 0, self = 0, leaks_below = 0;
      for (std::size_t i = 0; i < rays.size(); ++i) {
        const bool bad = hits[i].prim < 2;
        if (h > offsets[i]) {
          ++held;
          leaks += hits[i].prim < 0;
          self += hits[i].prim == 0 || hits[i].prim == 1;
        } else {
          leaks_below += bad;
        }
      }
      std::printf(
          "T %g h %g: %zu of %zu floor points have h above their offset; leaks %zu, "
          "self-hits %zu; where h is below it, %zu unshadowed\n",
          far, h, held, rays.size(), leaks, self, leaks_below);
      EXPECT_EQ(leaks, 0u);
      EXPECT_EQ(self, 0u);
      // At the origin the floor's error bound is tiny, so every gap is held to the property.
      if (far == 0.0f) EXPECT_EQ(held, rays.size());
      if (h >= 1e-2f) EXPECT_EQ(held, rays.size()) << "a 1e-2 gap must exceed every offset";
    }
}

// Case 7: a point light lying on the ceiling, the floor below, a small occluder just under the
// light at 0.999 of the way. The ceiling the light lies on must not shadow the floor (the far end
// of the shadow ray is the light, not the surface it sits on), and floor points whose segment to
// the light crosses the occluder are shadowed. The kernel has point lights only: the survey's quad
// area light variant does not apply.
TEST_P(HardCases, ShadowRayFarEndFindsTheOccluderAndNotTheLightsSurface) {
  Scene s;
  s.materials = {matte()};
  add_quad(s, {-4, -4, 0}, {4, -4, 0}, {4, 4, 0}, {-4, 4, 0}, 0);  // floor
  add_quad(s, {-4, -4, 2}, {-4, 4, 2}, {4, 4, 2}, {4, -4, 2}, 0);  // ceiling, facing down
  const float a = 3e-4f, zo = 0.999f * 2.0f;
  add_quad(s, {-a, -a, zo}, {-a, a, zo}, {a, a, zo}, {a, -a, zo}, 0);  // the occluder
  const glm::vec3 lpos(0.0f, 0.0f, 2.0f);
  s.lights.push_back(PointLight{lpos, glm::vec3(1.0f)});
  s.validate();
  auto ds = upload(s);
  const Camera cam{{0.0f, 0.0f, 1.0f}, {0.0f, 0.0f, 0.0f}, {0.0f, 1.0f, 0.0f}, 60.0f};
  FrameParams frame = make_frame(cam, s.lights, glm::vec3(0.0f), 32, 32);
  for (const std::uint32_t query : {OCT_SHADOW_QUERY_ANY_HIT, OCT_SHADOW_QUERY_CLOSEST_HIT}) {
    frame.frame.shadow_query = query;
    std::vector<OctPixel> px;
    backend_->render(*ds, frame, px);
    const std::vector<OctRay> rays = camera_rays(frame);
    const float ambient = s.materials[0].ambient.x;
    std::size_t blocked = 0, clear = 0;
    for (std::size_t i = 0; i < px.size(); ++i) {
      ASSERT_LE(px[i].hit.prim, 1) << "pixel " << i << " does not see the floor";
      const glm::dvec3 o(rays[i].org_tmin.x, rays[i].org_tmin.y, rays[i].org_tmin.z);
      const glm::dvec3 d(rays[i].dir_tmax.x, rays[i].dir_tmax.y, rays[i].dir_tmax.z);
      const glm::dvec3 p = o + static_cast<double>(px[i].hit.t) * d;
      // Where the segment from p to the light crosses the occluder's plane.
      const glm::dvec3 q = p + (glm::dvec3(lpos) - p) * ((zo - p.z) / (lpos.z - p.z));
      const double m = std::max(std::abs(q.x), std::abs(q.y));
      if (m < 0.95 * a) {
        ++blocked;
        EXPECT_EQ(px[i].color.x, ambient) << "pixel " << i << ": the occluder was not found";
      } else if (m > 1.05 * a) {
        ++clear;
        EXPECT_GT(px[i].color.x, ambient + 0.1f)
            << "pixel " << i << ": shadowed by the ceiling the light lies on";
      }
    }
    EXPECT_GT(blocked, px.size() / 10);
    EXPECT_GT(clear, px.size() / 10);
  }
}

// Case 12: triangles lying in the octree's split planes (x, y, z = -0.5, 0, 0.5 of a [-1, 1]
// cube, whose cells at depth 1 to 3 have faces there) with every vertex on a cell corner, and
// rays aimed at those vertices and at edge midpoints, and along the grid lines in the planes: the
// octree walk gives the primitive id and t of the exhaustive kernel, bit for bit.
TEST_P(HardCases, GeometryOnCellBoundariesMatchesExhaustiveBitwise) {
  Scene s;
  s.materials = {Material{}};
  const float g[] = {-1.0f, -0.5f, 0.0f, 0.5f, 1.0f};
  for (int axis = 0; axis < 3; ++axis)
    for (const float c : {-0.5f, 0.0f, 0.5f})
      for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) {
          auto pt = [&](float u, float v) {
            glm::vec3 p;
            p[axis] = c;
            p[(axis + 1) % 3] = u;
            p[(axis + 2) % 3] = v;
            return p;
          };
          // Half of the grid squares carry a triangle, alternating, so rays reach the ones behind.
          if ((i + j + axis) % 2) continue;
          const auto b = static_cast<std::uint32_t>(s.vertices.size());
          s.vertices.insert(s.vertices.end(), {pt(g[i], g[j]), pt(g[i + 1], g[j]),
                                               pt(g[i + 1], g[j + 1]), pt(g[i], g[j + 1])});
          s.triangles.push_back(Triangle{{b, b + 1, b + 2}, 0});
          s.triangles.push_back(Triangle{{b, b + 2, b + 3}, 0});
        }
  s.validate();
  PipelineOptions flat;
  flat.layout = Layout::Exhaustive;
  const PreparedRun exhaustive = prepare_run(s, flat);
  auto eds = backend_->upload(exhaustive.prepared);
  auto ds = upload(s, 2);
  const float4 root = run_.prepared.info.root_box;
  RecordProperty("root_box", std::to_string(root.x) + " " + std::to_string(root.y) + " " +
                                 std::to_string(root.z) + " " + std::to_string(root.w));
  std::mt19937 rng(12);
  std::uniform_real_distribution<float> u(-1.5f, 1.5f);
  std::uniform_int_distribution<std::size_t> pick(0, s.triangles.size() - 1);
  std::vector<OctRay> rays;
  auto aim = [&](glm::vec3 o, glm::vec3 target) {
    const glm::vec3 d = target - o;
    rays.push_back(OctRay{float4{o.x, o.y, o.z, 0.0f}, float4{d.x, d.y, d.z, INFINITY}});
  };
  for (int k = 0; k < 20000; ++k) {
    const Triangle& t = s.triangles[pick(rng)];
    const glm::vec3 a = s.vertices[t.v[0]], b = s.vertices[t.v[1]], c = s.vertices[t.v[2]];
    const glm::vec3 o(u(rng), u(rng), u(rng));
    const glm::vec3 targets[] = {a, 0.5f * (a + b), 0.5f * (b + c), 0.5f * (c + a)};
    aim(o, targets[k % 4]);
  }
  // Rays along the grid lines and through the cell corners, lying in the split planes.
  for (const float y : g)
    for (const float z : g)
      for (int axis = 0; axis < 3; ++axis) {
        glm::vec3 o(0.0f), d(0.0f);
        o[axis] = -2.0f;
        o[(axis + 1) % 3] = y;
        o[(axis + 2) % 3] = z;
        d[axis] = 1.0f;
        aim(o, o + d);
        d[(axis + 1) % 3] = 0.5f;  // slanted within the plane, through further corners
        aim(o, o + d);
      }
  std::vector<OctHit> want, got;
  backend_->trace(*eds, rays, want);
  backend_->trace(*ds, rays, got);
  ASSERT_EQ(got.size(), rays.size());
  std::size_t differ = 0, hits = 0;
  for (std::size_t i = 0; i < rays.size(); ++i) {
    hits += want[i].prim >= 0;
    if ((got[i].prim != want[i].prim || std::memcmp(&got[i].t, &want[i].t, sizeof(float)) != 0) &&
        ++differ <= 5)
      ADD_FAILURE() << "ray " << i << ": prim " << got[i].prim << " t " << got[i].t
                    << ", exhaustive prim " << want[i].prim << " t " << want[i].t;
  }
  EXPECT_EQ(differ, 0u) << "of " << rays.size() << " rays";
  EXPECT_GT(hits, rays.size() / 2);
}

INSTANTIATE_TEST_SUITE_P(AllBackends, HardCases, testing::ValuesIn(test::every_backend_pairing()),
                         test::backend_pairing_name);

}  // namespace
}  // namespace octrace
