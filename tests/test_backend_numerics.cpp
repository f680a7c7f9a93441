// Hard cases from the numerics survey (../shared/reference/numerics.md section 7), run through
// the octree on every backend and layout: closed-mesh cracks at large offsets (case 1), invalid
// rays (case 16) and exact-zero direction components (case 11).
#include <gtest/gtest.h>

#include <cmath>
#include <glm/gtc/matrix_transform.hpp>
#include <memory>
#include <random>

#include "backend_or_skip.h"
#include "octrace/error.h"
#include "octrace/pipeline.h"
#include "octrace/reference.h"
#include "octrace/registry.h"
#include "octrace/scenes.h"

namespace octrace {
namespace {

using Param = std::tuple<std::string, Layout, Traversal>;

std::string param_name(const testing::TestParamInfo<Param>& info) {
  return std::get<0>(info.param) + "_" + layout_name(std::get<1>(info.param)) + "_" +
         traversal_name(std::get<2>(info.param));
}

std::vector<Param> all_params() {
  std::vector<Param> v;
  for (const char* backend : {"tbb", "opencl", "cuda"})
    for (const auto& [layout, traversal] : layout_traversal_pairs())
      v.emplace_back(backend, layout, traversal);
  return v;
}

class Numerics : public testing::TestWithParam<Param> {
 protected:
  void SetUp() override{OCT_BACKEND_OR_SKIP(
      backend_, std::get<0>(GetParam()))} std::unique_ptr<DeviceScene> upload(const Scene& s) {
    PipelineOptions o;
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

OctRay ray_to(const glm::vec3& o, const glm::vec3& target) {
  const glm::vec3 d = target - o;
  return OctRay{float4{o.x, o.y, o.z, 0.0f}, float4{d.x, d.y, d.z, INFINITY}};
}

// Case 1: a closed sphere of radius 2 far from the origin; rays from points near its centre aimed
// exactly at vertices and edge midpoints, where a non-watertight test lets rays through the
// cracks between neighbouring triangles. Every ray starts inside, so every ray must hit.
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

INSTANTIATE_TEST_SUITE_P(AllBackends, Numerics, testing::ValuesIn(all_params()), param_name);

}  // namespace
}  // namespace octrace
