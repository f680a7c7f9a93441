// build_sparse_layout, the octree build and the sparse packing in one pass (prepare_run's path),
// against the two steps it replaces, pack_layout(build_octree(...), Layout::Sparse): every byte of
// both buffers, the parameters, the root cube, the statistics, serial and parallel, on the models
// and on built-in and generated scenes; and the same refusal when the layout is too large.
#include <gtest/gtest.h>
#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cstring>
#include <string>
#include <vector>

#include "octrace/error.h"
#include "octrace/octree.h"
#include "octrace/octree_layout.h"
#include "octrace/pipeline.h"
#include "octrace/scenes.h"
#include "test_octree_support.h"
#include "test_support.h"

namespace octrace {
namespace {

using namespace octree_test;

template <class T>
bool same_bytes(const T& a, const T& b) {
  return a.size() == b.size() &&
         (a.empty() ||
          std::memcmp(a.data(), b.data(), a.size() * sizeof(typename T::value_type)) == 0);
}

void expect_same_layout(const PackedLayout& a, const PackedLayout& b) {
  EXPECT_EQ(a.layout, b.layout);
  EXPECT_EQ(a.sparse_nodes.size(), b.sparse_nodes.size());
  EXPECT_TRUE(same_bytes(a.sparse_nodes, b.sparse_nodes)) << "sparse_nodes differ";
  EXPECT_TRUE(same_bytes(a.sparse_prims, b.sparse_prims)) << "sparse_prims differ";
  EXPECT_TRUE(same_bytes(a.sparse_prims16, b.sparse_prims16)) << "sparse_prims16 differ";
  EXPECT_TRUE(same_bytes(a.sparse_prims8, b.sparse_prims8)) << "sparse_prims8 differ";
  EXPECT_EQ(std::memcmp(&a.sparse_params, &b.sparse_params, sizeof a.sparse_params), 0);
  EXPECT_EQ(std::memcmp(&a.root_box, &b.root_box, sizeof a.root_box), 0);
  EXPECT_EQ(std::memcmp(&a.root_origin, &b.root_origin, sizeof a.root_origin), 0);
  EXPECT_EQ(a.max_depth, b.max_depth);
  EXPECT_EQ(a.stats.nodes, b.stats.nodes);
  EXPECT_EQ(a.stats.used_nodes, b.stats.used_nodes);
  EXPECT_EQ(a.stats.leaves, b.stats.leaves);
  EXPECT_EQ(a.stats.empty_leaves, b.stats.empty_leaves);
  EXPECT_EQ(a.stats.internal, b.stats.internal);
  EXPECT_EQ(a.stats.leaf_refs, b.stats.leaf_refs);
  EXPECT_EQ(a.stats.bytes, b.stats.bytes);
  EXPECT_EQ(a.stats.depth, b.stats.depth);
  EXPECT_TRUE(a.linear_nodes.empty() && a.hash_nodes.empty() && a.leaf_matrix.empty());
}

// Both ways, in each build mode, on `threads` TBB threads.
void expect_fused_equals_two_steps(const Scene& s, const OctreeParams& p, int threads = 2) {
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                            static_cast<std::size_t>(threads));
  tbb::task_arena arena(threads);
  arena.execute([&] {
    const LayoutLimits limits;
    const PackedLayout two_steps = pack_layout(build_octree(s, p), Layout::Sparse, limits);
    for (OctreeBuildMode mode :
         {OctreeBuildMode::Auto, OctreeBuildMode::Serial, OctreeBuildMode::Parallel}) {
      SCOPED_TRACE(::testing::Message()
                   << "mode " << static_cast<int>(mode) << ", " << threads << " threads, depth "
                   << p.max_depth << ", " << p.max_prims_per_leaf << " per leaf");
      int build_threads = 0;
      const PackedLayout fused =
          build_sparse_layout(s, p, limits, OctreeBuildOptions{mode}, &build_threads);
      expect_same_layout(fused, two_steps);
      EXPECT_EQ(build_threads, build_octree(s, p, OctreeBuildOptions{mode}).build_threads);
    }
  });
}

TEST(SparseFused, GeneratedScenesMatchTheTwoSteps) {
  expect_fused_equals_two_steps(make_soup(3000, 7), OctreeParams{7, 8});
  expect_fused_equals_two_steps(make_soup(40000, 3, 0.2f), OctreeParams{7, 8}, 1);
  expect_fused_equals_two_steps(make_soup(40000, 3, 0.2f), OctreeParams{8, 2}, 4);
  expect_fused_equals_two_steps(make_cloud(5000, 11), OctreeParams{10, 1});
  expect_fused_equals_two_steps(make_sixty_four_face_scene(), OctreeParams{3, 1});
}

TEST(SparseFused, BuiltinScenesMatchTheTwoSteps) {
  for (const char* spec : {"builtin:default", "builtin:room", "builtin:sphere:6",
                           "builtin:points:16000", "builtin:points:250000"}) {
    SCOPED_TRACE(spec);
    const bool points = std::string(spec).find("points") != std::string::npos;
    expect_fused_equals_two_steps(load_scene(spec),
                                  points ? OctreeParams{10, 1} : OctreeParams{7, 8});
  }
}

TEST(SparseFused, SmallAndEmptyScenesMatchTheTwoSteps) {
  expect_fused_equals_two_steps(Scene{}, OctreeParams{7, 8});
  expect_fused_equals_two_steps(make_soup(1, 5), OctreeParams{7, 8});
  expect_fused_equals_two_steps(make_soup(200, 5), OctreeParams{0, 8});
}

TEST(SparseFused, ModelsMatchTheTwoSteps) {
  int found = 0;
  for (const char* file : {"bun_zipper.ply", "horse.ply", "teapot.obj", "CornellBox-Original.obj",
                           "bun_zipper_res4.ply"}) {
    const auto path = test::model_path(file);
    if (path.empty()) continue;
    ++found;
    SCOPED_TRACE(file);
    const Scene s = load_scene(path.string());
    expect_fused_equals_two_steps(s, OctreeParams{7, 8});
    if (std::string(file) == "bun_zipper.ply")
      expect_fused_equals_two_steps(s, OctreeParams{10, 8});
  }
  if (found == 0) GTEST_SKIP() << "no model found: ../shared/models is absent";
}

// prepare_run takes the fused path; its buffers are the two steps' too.
TEST(SparseFused, PrepareRunUsesTheSameBytes) {
  const Scene s = load_scene("builtin:sphere:6");
  PipelineOptions o;
  o.layout = Layout::Sparse;
  const PackedLayout two_steps = pack_layout(build_octree(s, o.octree), Layout::Sparse, o.limits);
  o.slots = SlotOrder::Id;  // leaf references are then primitive ids
  const PreparedRun run = prepare_run(s, o);
  EXPECT_TRUE(same_bytes(run.prepared.sparse_nodes, two_steps.sparse_nodes));
  EXPECT_TRUE(same_bytes(run.prepared.sparse_prims, two_steps.sparse_prims));
  EXPECT_EQ(run.prepared.layout_stats.bytes, two_steps.stats.bytes);
  EXPECT_NEAR(run.octree_ms + run.layout_ms, run.build_ms, 1e-6);
  // In Morton slots the tree is the same and each leaf holds the same primitives, named by their
  // slots.
  o.slots = SlotOrder::Morton;
  const PreparedRun slotted = prepare_run(s, o);
  const PreparedScene& m = slotted.prepared;
  ASSERT_TRUE(same_bytes(m.sparse_nodes, two_steps.sparse_nodes));
  ASSERT_EQ(m.sparse_prims.size(), two_steps.sparse_prims.size());
  ASSERT_EQ(m.info.sparse.prim_refs, two_steps.sparse_params.prim_refs);
  const std::uint32_t k = m.info.sparse.ref_narrow;
  ASSERT_EQ(k, two_steps.sparse_params.ref_narrow);
  std::vector<std::int32_t> slots(m.info.sparse.prim_refs), prims(slots.size()), ids(slots.size());
  for (std::size_t r = 0; r < prims.size(); ++r) {
    slots[r] = sparse_ref_at(m, k, r);
    prims[r] = m.slot_prims[static_cast<std::size_t>(slots[r])];
    ids[r] = sparse_ref_at(two_steps, k, r);
  }
  for (const OctSparseNode& n : m.sparse_nodes)
    if (n.meta & OCT_SPARSE_LEAF_BIT)
      std::sort(prims.begin() + n.first, prims.begin() + n.first + (n.meta & ~OCT_SPARSE_LEAF_BIT));
  EXPECT_EQ(prims, ids);
  EXPECT_NE(slots, ids) << "the Morton slots are the id order on this scene; the check proves "
                           "nothing";
}

TEST(SparseFused, TooLargeIsRefusedWithTheSameMessage) {
  const Scene s = make_cloud(2000, 41);
  const OctreeParams p{7, 1};
  const CanonicalOctree t = build_octree(s, p);
  LayoutLimits small;
  small.max_bytes =
      sparse_layout_bytes(t.nodes.size() - t.empty_leaves, t.leaf_prims.size(), 1999u) - 1;
  std::string two_steps, fused;
  try {
    pack_layout(t, Layout::Sparse, small);
  } catch (const Error& e) {
    two_steps = e.what();
  }
  try {
    build_sparse_layout(s, p, small);
  } catch (const Error& e) {
    fused = e.what();
  }
  EXPECT_NE(two_steps.find("the sparse layout"), std::string::npos) << two_steps;
  EXPECT_EQ(fused, two_steps);
  small.max_bytes += 1;
  EXPECT_EQ(build_sparse_layout(s, p, small).stats.bytes, small.max_bytes);
}

}  // namespace
}  // namespace octrace
