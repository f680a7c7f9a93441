// The octree builder's trees are exactly those of its exact overlap tests, the public
// triangle_box_overlap and sphere_box_overlap: a primitive reaches a node when it passes the test
// of every node from the root's children down to it, and every leaf lists exactly the primitives
// that reach it (empty leaves none). The builder answers most of those tests with shortcuts
// (float bounds, corners inside a child, two children's separating-axis tests at once,
// core/src/octree_classify.h) that must give the same answers bit for bit, so the trees and the
// layouts packed from them stay the same when the shortcuts change; this walks the tree with the
// plain tests and compares. Conservativeness against an independent oracle is test_octree.cpp's.

#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "octrace/octree.h"
#include "octrace/scenes.h"
#include "test_octree_support.h"
#include "test_support.h"

namespace octrace {
namespace {

using namespace octree_test;

// Whether primitive id passes the exact test of the cube (centre, half), both relative to the
// tree's origin. The builder classifies primitives moved into that frame, and the move is exact
// (tree_origin), so the same subtraction here gives the builder's coordinates.
bool exact_overlap(const Scene& s, const glm::vec3& origin, std::uint32_t id,
                   const glm::vec3& centre, float half) {
  if (id < s.triangles.size()) {
    const Triangle& t = s.triangles[id];
    return triangle_box_overlap(centre, half, s.vertices[t.v[0]] - origin,
                                s.vertices[t.v[1]] - origin, s.vertices[t.v[2]] - origin);
  }
  const Sphere& sp = s.spheres[id - s.triangles.size()];
  return sphere_box_overlap(centre, half, sp.centre - origin, sp.radius);
}

// Walks the tree from the root, which lists every primitive, filtering each internal node's list
// through the exact test of each child; every leaf's list must be the filtered one, in id order.
// Returns how many leaves it compared.
std::size_t expect_exact_tree(const Scene& s, const CanonicalOctree& t) {
  struct Item {
    std::int32_t node;
    std::vector<std::uint32_t> prims;
  };
  std::vector<Item> stack(1);
  stack[0].node = 0;
  for (std::uint32_t i = 0; i < s.prim_count(); ++i) stack[0].prims.push_back(i);
  std::size_t leaves = 0;
  while (!stack.empty()) {
    Item item = std::move(stack.back());
    stack.pop_back();
    const OctreeNode& n = t.nodes[static_cast<std::size_t>(item.node)];
    if (n.kind == OCT_NODE_INTERNAL) {
      for (int o = 0; o < 8; ++o) {
        const OctreeNode& c = t.nodes[static_cast<std::size_t>(n.children[o])];
        Item child{n.children[o], {}};
        for (std::uint32_t id : item.prims)
          if (exact_overlap(s, t.origin, id, c.centre, c.half)) child.prims.push_back(id);
        stack.push_back(std::move(child));
      }
      continue;
    }
    ++leaves;
    const std::vector<std::uint32_t> listed =
        n.kind == OCT_NODE_LEAF ? leaf_list(t, n) : std::vector<std::uint32_t>{};
    EXPECT_EQ(listed, item.prims) << "leaf " << n.key << " at level " << n.level;
    if (listed != item.prims) return leaves;  // one report is enough
  }
  return leaves;
}

void expect_exact(const Scene& s, const OctreeParams& p) {
  // Auto takes the four-lane tests where this CPU has AVX2, which the build machines do; Baseline
  // always the two-lane ones.
  for (OctreeBuildIsa isa : {OctreeBuildIsa::Auto, OctreeBuildIsa::Baseline}) {
    for (OctreeBuildMode mode : {OctreeBuildMode::Serial, OctreeBuildMode::Parallel}) {
      SCOPED_TRACE(std::string(mode == OctreeBuildMode::Serial ? "serial" : "parallel") +
                   (isa == OctreeBuildIsa::Auto ? ", auto" : ", baseline"));
      OctreeBuildOptions o;
      o.mode = mode;
      o.isa = isa;
      const CanonicalOctree t = build_octree(s, p, o);
      EXPECT_GT(expect_exact_tree(s, t), 1u);
    }
  }
}

// Triangles the shortcuts find hard: on the dyadic planes between cells (axis-aligned, and
// tilted with corners on the planes), slivers, segments and points, some spanning the whole
// scene, with a few spheres among them.
Scene make_hard_scene(std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> grid(0, 16);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  Scene s;
  const auto vertex = [&](glm::vec3 v) {
    s.vertices.push_back(v);
    return static_cast<std::uint32_t>(s.vertices.size() - 1);
  };
  const auto on_grid = [&] { return glm::vec3(grid(rng), grid(rng), grid(rng)) * 0.0625f; };
  for (int i = 0; i < 400; ++i) {
    glm::vec3 a = on_grid(), b = on_grid(), c = on_grid();
    switch (i % 5) {
      case 0:  // in an axis plane on the grid
        b[i % 3] = a[i % 3];
        c[i % 3] = a[i % 3];
        break;
      case 1:  // a sliver
        c = a + (b - a) * u(rng) + glm::vec3(1e-6f, 0.0f, 0.0f);
        break;
      case 2:  // a segment or a point
        c = b;
        if (i % 10 == 2) b = a, c = a;
        break;
      case 3:  // off the grid
        a += glm::vec3(u(rng), u(rng), u(rng)) * 0.01f;
        break;
      default:  // corners on the grid
        break;
    }
    s.triangles.push_back(Triangle{{vertex(a), vertex(b), vertex(c)}, 0});
  }
  for (int i = 0; i < 40; ++i)
    s.spheres.push_back(Sphere{on_grid(), i % 2 ? 0.0625f : 0.01f * u(rng), 0});
  return with_material(s);
}

TEST(OctreeExact, HardScenesAreTheExactTestsTrees) {
  for (std::uint32_t seed : {1u, 2u, 3u}) {
    SCOPED_TRACE(::testing::Message() << "seed " << seed);
    expect_exact(make_hard_scene(seed), OctreeParams{7, 2});
  }
}

TEST(OctreeExact, SoupsNearAndFarFromTheOriginAreTheExactTestsTrees) {
  expect_exact(make_soup(600, 21), OctreeParams{7, 2});
  Scene far = make_soup(300, 22);
  for (auto& v : far.vertices) v = v * 0.01f + glm::vec3(1.0e4f, -3.0e3f, 250.0f);
  expect_exact(far, OctreeParams{7, 1});
}

TEST(OctreeExact, BuiltinScenesAreTheExactTestsTrees) {
  for (const char* spec :
       {"builtin:boxes", "builtin:room", "builtin:default", "builtin:points:3000"}) {
    SCOPED_TRACE(spec);
    expect_exact(load_scene(spec), OctreeParams{8, 2});
  }
}

TEST(OctreeExact, ModelsAreTheExactTestsTrees) {
  for (const char* file : {"teapot.obj", "CornellBox-Original.obj", "bun_zipper_res4.ply"}) {
    SCOPED_TRACE(file);
    OCT_MODEL_OR_SKIP(path, file);
    expect_exact(load_scene(path.string()), OctreeParams{7, 8});
  }
}

}  // namespace
}  // namespace octrace
