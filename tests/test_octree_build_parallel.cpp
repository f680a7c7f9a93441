// The parallel octree build (OctreeBuildMode::Parallel) against the serial one: the same nodes in
// the same order, field for field, and the same leaf lists, at 1, 2 and 4 TBB threads, on scenes
// above the size at which OctreeBuildMode::Auto goes parallel.

#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <string>

#include "octrace/octree.h"
#include "octrace/scenes.h"
#include "test_octree_support.h"
#include "test_support.h"

namespace octrace {
namespace {

using namespace octree_test;

// Every field of every node, the leaf lists and the counters; the first difference is reported
// with its node index and key.
void expect_same_tree(const CanonicalOctree& a, const CanonicalOctree& b) {
  EXPECT_EQ(a.centre, b.centre);
  EXPECT_EQ(a.half, b.half);
  EXPECT_EQ(a.depth, b.depth);
  EXPECT_EQ(a.leaves, b.leaves);
  EXPECT_EQ(a.empty_leaves, b.empty_leaves);
  EXPECT_EQ(a.internal, b.internal);
  EXPECT_EQ(a.max_leaf_prims, b.max_leaf_prims);
  ASSERT_EQ(a.nodes.size(), b.nodes.size());
  for (std::size_t i = 0; i < a.nodes.size(); ++i) {
    const OctreeNode &x = a.nodes[i], &y = b.nodes[i];
    SCOPED_TRACE(::testing::Message() << "node " << i << ", key " << x.key);
    ASSERT_EQ(x.key, y.key);
    ASSERT_EQ(x.kind, y.kind);
    ASSERT_EQ(x.level, y.level);
    ASSERT_EQ(x.centre, y.centre);
    ASSERT_EQ(x.half, y.half);
    ASSERT_TRUE(std::equal(x.children, x.children + 8, y.children));
    ASSERT_EQ(x.first_prim, y.first_prim);
    ASSERT_EQ(x.prim_count, y.prim_count);
    if (x.kind == OCT_NODE_LEAF) ASSERT_EQ(leaf_list(a, x), leaf_list(b, y));
  }
  EXPECT_EQ(a.leaf_prims, b.leaf_prims);
}

// The parallel build on exactly `threads` TBB threads: the global limit allows that many, and an
// arena of that size runs the build.
CanonicalOctree build_on(int threads, const Scene& s, const OctreeParams& p) {
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                            static_cast<std::size_t>(threads));
  tbb::task_arena arena(threads);
  CanonicalOctree t;
  arena.execute([&] { t = build_octree(s, p, OctreeBuildOptions{OctreeBuildMode::Parallel}); });
  return t;
}

void expect_parallel_equals_serial(const Scene& s, const OctreeParams& p) {
  const CanonicalOctree serial = build_octree(s, p, OctreeBuildOptions{OctreeBuildMode::Serial});
  EXPECT_EQ(serial.build_threads, 1);
  ASSERT_GT(serial.internal, 8u) << "too small a tree to exercise the parallel levels";
  for (int threads : {1, 2, 4}) {
    SCOPED_TRACE(::testing::Message() << threads << " threads, depth " << p.max_depth << ", "
                                      << p.max_prims_per_leaf << " per leaf");
    const CanonicalOctree parallel = build_on(threads, s, p);
    EXPECT_EQ(parallel.build_threads, threads);
    expect_same_tree(serial, parallel);
  }
}

TEST(OctreeBuildParallel, TriangleSoupMatchesSerial) {
  const Scene s = make_soup(40000, 31, 0.2f);
  expect_parallel_equals_serial(s, OctreeParams{7, 8});
  expect_parallel_equals_serial(s, OctreeParams{9, 2});
}

TEST(OctreeBuildParallel, PointCloudMatchesSerial) {
  const Scene s = make_cloud(32000, 8);
  expect_parallel_equals_serial(s, OctreeParams{8, 1});
}

TEST(OctreeBuildParallel, TrianglesAndSpheresMatchSerial) {
  Scene s = make_soup(20000, 12, 0.3f);
  for (const Sphere& sp : make_cloud(16000, 12).spheres)
    s.spheres.push_back(Sphere{sp.centre * (1.0f / 40.0f), 0.01f, 0});
  expect_parallel_equals_serial(s, OctreeParams{8, 4});
}

TEST(OctreeBuildParallel, SubdividedSphereMatchesSerial) {
  const Scene s = load_scene("builtin:sphere:6");
  ASSERT_GT(s.triangles.size(), 20000u);
  expect_parallel_equals_serial(s, OctreeParams{8, 8});
}

TEST(OctreeBuildParallel, BunnyMatchesSerial) {
  OCT_MODEL_OR_SKIP(path, "bun_zipper.ply");
  const Scene s = load_ply(path.string());
  ASSERT_EQ(s.triangles.size(), 69451u);
  expect_parallel_equals_serial(s, OctreeParams{7, 8});
  expect_parallel_equals_serial(s, OctreeParams{10, 8});
}

TEST(OctreeBuildParallel, AutoGoesParallelOnlyForLargeScenes) {
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
  tbb::task_arena arena(2);
  arena.execute([] {
    EXPECT_EQ(build_octree(make_soup(500, 3), OctreeParams{6, 4}).build_threads, 1);
    EXPECT_EQ(build_octree(make_soup(2000, 3), OctreeParams{6, 4}).build_threads, 2);
    EXPECT_EQ(build_octree(make_soup(40000, 3, 0.2f), OctreeParams{6, 4}).build_threads, 2);
  });
  tbb::task_arena single(1);
  single.execute([] {
    EXPECT_EQ(build_octree(make_soup(40000, 3, 0.2f), OctreeParams{6, 4}).build_threads, 1);
  });
}

}  // namespace
}  // namespace octrace
