// The tri_vertices geometry buffer (core/kernel/base/buffer_list.h): prepare_scene fills it with
// each primitive's corners in primitive order (zeros for a sphere), and check_prepared_scene, which
// every backend's upload calls, refuses a buffer that is short or disagrees with prims and
// vertices, since the kernel reads triangles from it alone.
#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <utility>

#include "octrace/error.h"
#include "octrace/pipeline.h"
#include "octrace/prepared_scene.h"
#include "octrace/scenes.h"

namespace octrace {
namespace {

bool same(const float4& a, const float4& b) { return std::memcmp(&a, &b, sizeof(float4)) == 0; }

PreparedScene prepared(const char* spec) {
  PipelineOptions o;
  return prepare_run(load_scene(spec), o).prepared;
}

TEST(TriVertices, HoldEachTrianglesCornersAndZerosForSpheres) {
  const Scene s = load_scene("builtin:default");
  ASSERT_FALSE(s.triangles.empty());
  ASSERT_FALSE(s.spheres.empty());
  const PreparedScene p = prepared("builtin:default");
  ASSERT_EQ(p.tri_vertices.size(), 3 * p.prims.size());
  ASSERT_EQ(p.slot_prims.size(), p.prims.size());
  std::size_t triangles = 0, spheres = 0;
  for (std::size_t k = 0; k < p.prims.size(); ++k) {  // slot k holds primitive slot_prims[k]
    const OctPrim& prim = p.prims[static_cast<std::size_t>(p.slot_prims[k])];
    if ((prim.meta >> OCT_PRIM_KIND_SHIFT) == OCT_PRIM_TRIANGLE) {
      ++triangles;
      EXPECT_TRUE(same(p.tri_vertices[3 * k], p.vertices[prim.v0])) << k;
      EXPECT_TRUE(same(p.tri_vertices[3 * k + 1], p.vertices[prim.v1])) << k;
      EXPECT_TRUE(same(p.tri_vertices[3 * k + 2], p.vertices[prim.v2])) << k;
    } else {
      ++spheres;
      for (int c = 0; c < 3; ++c)
        EXPECT_TRUE(same(p.tri_vertices[3 * k + c], float4{0, 0, 0, 0})) << k;
    }
  }
  EXPECT_EQ(triangles, s.triangles.size());
  EXPECT_EQ(spheres, s.spheres.size());
  EXPECT_NO_THROW(check_prepared_scene(p, "test"));
}

// The kernel finds a sphere from its primitive id (geom/primitive.h, prim_sphere_index): the
// spheres are the last primitives, in order, and the upload check refuses any other order.
TEST(TriVertices, SpheresAreTheLastPrimitivesInOrderAndUploadRefusesOtherwise) {
  const PreparedScene p = prepared("builtin:default");
  const std::size_t first = p.info.prim_count - p.info.sphere_count;
  ASSERT_GT(p.info.sphere_count, 1u);
  ASSERT_GT(first, 0u);
  for (std::size_t k = 0; k < p.prims.size(); ++k) {
    const bool sphere = (p.prims[k].meta >> OCT_PRIM_KIND_SHIFT) == OCT_PRIM_SPHERE;
    EXPECT_EQ(sphere, k >= first) << k;
    if (sphere) EXPECT_EQ(static_cast<std::size_t>(p.prims[k].v0), k - first) << k;
  }
  PreparedScene swapped = p;  // two spheres' records exchanged
  std::swap(swapped.prims[first], swapped.prims[first + 1]);
  EXPECT_THROW(check_prepared_scene(swapped, "test"), Error);
  PreparedScene mixed = p;  // a triangle after the first sphere
  std::swap(mixed.prims[first - 1], mixed.prims[first]);
  mixed.tri_vertices = tri_vertices_of(mixed);
  try {
    check_prepared_scene(mixed, "test");
    FAIL() << "a triangle among the spheres was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("the spheres must be the last"), std::string::npos)
        << e.what();
  }
}

TEST(TriVertices, UploadCheckRefusesACornerThatDisagrees) {
  PreparedScene p = prepared("builtin:default");
  p.tri_vertices[7].y += 0.25f;  // corner 1 of primitive 2
  try {
    check_prepared_scene(p, "test");
    FAIL() << "a wrong corner was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("tri_vertices entry 7 is not corner 1 of primitive 2"),
              std::string::npos)
        << e.what();
  }
}

TEST(TriVertices, UploadCheckRefusesAShortBuffer) {
  PreparedScene p = prepared("builtin:default");
  p.tri_vertices.resize(p.tri_vertices.size() - 1);
  try {
    check_prepared_scene(p, "test");
    FAIL() << "a short buffer was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("tri_vertices (3 per primitive)"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace octrace
