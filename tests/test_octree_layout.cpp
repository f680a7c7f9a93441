// The device layouts (core/src/layouts/): walking the packed linear and hash layouts with
// the kernel's own rules reaches exactly the canonical tree, the leaf primitive matrix holds each
// leaf's list, sizes follow the thesis's accounting (Table 1, the 64-face example), and a linear
// layout that would not fit is refused before it is allocated.

#include <gtest/gtest.h>

#include <cstdio>
#include <set>

#include "octrace/error.h"
#include "octrace/octree.h"
#include "octrace/octree_layout.h"
#include "test_octree_kernel.h"
#include "test_octree_support.h"

namespace octrace {
namespace {

using namespace octree_test;

// Column `col` of the matrix read the way the kernel reads it: rows until the first -1. The rest
// of the column must be padding.
std::vector<std::uint32_t> matrix_column(const PackedLayout& p, std::int32_t col) {
  std::vector<std::uint32_t> out;
  bool ended = false;
  for (std::uint32_t r = 0; r < p.matrix_params.rows; ++r) {
    const std::int32_t id = p.leaf_matrix.at(static_cast<std::size_t>(r) * p.matrix_params.columns +
                                             static_cast<std::size_t>(col));
    if (id < 0) ended = true;
    if (ended) {
      EXPECT_EQ(id, -1) << "column " << col << " row " << r << " after the end of the list";
    } else {
      out.push_back(static_cast<std::uint32_t>(id));
    }
  }
  return out;
}

// The layout's node records, whichever layout it is: both thesis layouts store the thesis record,
// so the tests read them through one view.
struct RecordView {
  float4 box;
  std::uint32_t key;
  std::int32_t leaf, kind, level;
};

std::vector<RecordView> records(const PackedLayout& p) {
  std::vector<RecordView> out;
  auto add = [&](const auto& v) {
    for (const auto& n : v) out.push_back(RecordView{n.box, n.key, n.leaf, n.kind, n.level});
  };
  if (p.layout == Layout::Linear) add(p.linear_nodes);
  if (p.layout == Layout::Hash) add(p.hash_nodes);
  return out;
}

// Walks the packed layout from layout_root with layout_child, alongside the canonical tree, through
// the kernel's layout interface (octree/layout.h).
void expect_walk_matches(const Scene& s, const CanonicalOctree& t, const PackedLayout& p) {
  const HostKernelScene ks(s, p);
  const OctKernelGlobals* kg = ks.kg();
  const std::vector<RecordView> recs = records(p);
  OctNodeRef root_node{};
  ASSERT_TRUE(layout_root(kg, &root_node));
  const int root = root_node.handle;
  EXPECT_EQ(recs.at(static_cast<std::size_t>(root)).key, 1u);
  if (p.layout == Layout::Linear) EXPECT_EQ(root, 0);
  std::vector<std::pair<std::size_t, int>> stack{{0, root}};
  std::set<int> handles;
  std::set<std::int32_t> columns;
  std::size_t visited = 0;
  while (!stack.empty()) {
    const auto [i, h] = stack.back();
    stack.pop_back();
    ++visited;
    ASSERT_TRUE(handles.insert(h).second) << "two nodes at handle " << h;
    const OctreeNode& c = t.nodes[i];
    OctNodeRef ref{};
    layout_node(kg, h, &ref);
    const RecordView& n = recs.at(static_cast<std::size_t>(h));
    ASSERT_EQ(ref.kind, n.kind);
    ASSERT_EQ(ref.leaf, n.leaf);
    ASSERT_EQ(ref.box.w, n.box.w);
    ASSERT_EQ(n.kind, c.kind) << "handle " << h;
    EXPECT_EQ(n.key, c.key);
    EXPECT_EQ(n.level, c.level);
    EXPECT_EQ(n.box.x, c.centre.x);
    EXPECT_EQ(n.box.y, c.centre.y);
    EXPECT_EQ(n.box.z, c.centre.z);
    EXPECT_EQ(n.box.w, c.half);
    if (c.kind == OCT_NODE_LEAF) {
      ASSERT_GE(n.leaf, 0);
      ASSERT_LT(static_cast<std::uint32_t>(n.leaf), p.matrix_params.columns);
      EXPECT_TRUE(columns.insert(n.leaf).second) << "column " << n.leaf << " shared";
      EXPECT_EQ(matrix_column(p, n.leaf), leaf_list(t, c)) << "leaf key " << c.key;
      // The layout interface hands out the same list.
      std::vector<std::uint32_t> via_interface;
      for (std::uint32_t k = 0;; ++k) {
        const int id = layout_leaf_prim(kg, &ref, k);
        if (id < 0) break;
        via_interface.push_back(static_cast<std::uint32_t>(id));
      }
      EXPECT_EQ(via_interface, leaf_list(t, c));
    } else {
      EXPECT_EQ(n.leaf, -1);
    }
    for (std::uint32_t o = 0; o < 8; ++o) {
      OctNodeRef cn{};
      const bool found = layout_child(kg, &ref, o, &cn) != 0;
      const int ch = found ? cn.handle : -1;
      if (found)
        EXPECT_EQ(cn.key, recs.at(static_cast<std::size_t>(ch)).key)
            << "child record differs from its slot";
      if (c.kind == OCT_NODE_INTERNAL) {
        ASSERT_TRUE(found) << "child " << o << " of key " << c.key << " not found";
        stack.emplace_back(static_cast<std::size_t>(c.children[o]), ch);
      } else if (found) {
        // Below a leaf the linear array may have slots; they must be unused.
        EXPECT_EQ(p.layout, Layout::Linear);
        EXPECT_EQ(recs.at(static_cast<std::size_t>(ch)).kind, OCT_NODE_INVALID);
      }
    }
  }
  EXPECT_EQ(visited, t.nodes.size());
  EXPECT_EQ(columns.size(), t.leaves);
  std::size_t used = 0;
  for (const RecordView& n : recs) {
    if (n.kind == OCT_NODE_INVALID) {
      EXPECT_EQ(n.key, 0u);
      EXPECT_EQ(n.leaf, -1);
    } else {
      ++used;
    }
  }
  EXPECT_EQ(used, t.nodes.size()) << "records that no walk reaches";
}

void expect_stats(const CanonicalOctree& t, const PackedLayout& p) {
  EXPECT_EQ(p.matrix_params.rows, std::max<std::uint32_t>(1u, t.max_leaf_prims));
  EXPECT_EQ(p.matrix_params.columns, t.leaves);
  EXPECT_EQ(p.leaf_matrix.size(),
            static_cast<std::size_t>(p.matrix_params.rows) * p.matrix_params.columns);
  const std::size_t nodes = records(p).size();
  EXPECT_EQ(p.stats.nodes, nodes);
  EXPECT_EQ(p.stats.used_nodes, t.nodes.size());
  EXPECT_EQ(p.stats.leaves, t.leaves);
  EXPECT_EQ(p.stats.empty_leaves, t.empty_leaves);
  EXPECT_EQ(p.stats.internal, t.internal);
  EXPECT_EQ(p.stats.leaf_refs, t.leaf_prims.size());
  EXPECT_EQ(p.stats.matrix_entries, p.leaf_matrix.size());
  EXPECT_EQ(p.stats.bytes, nodes * 32 + p.leaf_matrix.size() * 4);
  EXPECT_EQ(p.stats.depth, t.depth);
  EXPECT_EQ(p.max_depth, t.depth);
  EXPECT_EQ(p.root_box.x, t.centre.x);
  EXPECT_EQ(p.root_box.w, t.half);
  EXPECT_EQ(p.root_origin.x, t.origin.x);
  EXPECT_EQ(p.root_origin.y, t.origin.y);
  EXPECT_EQ(p.root_origin.z, t.origin.z);
}

void expect_linear_shape(const CanonicalOctree& t, const PackedLayout& p) {
  ASSERT_EQ(p.linear_nodes.size(), linear_node_count(t.depth));
  EXPECT_EQ(p.linear_params.node_count, p.linear_nodes.size());
  // Level L of a full tree occupies indices (8^L - 1)/7 .. (8^(L+1) - 1)/7 - 1, and leaves get
  // their columns in array order (thesis Figure 12).
  std::int32_t last_column = -1;
  for (std::size_t i = 0; i < p.linear_nodes.size(); ++i) {
    const OctLinearNode& n = p.linear_nodes[i];
    if (n.kind == OCT_NODE_INVALID) continue;
    EXPECT_GE(i, linear_node_count(n.level - 1));
    EXPECT_LT(i, linear_node_count(n.level));
    if (n.kind == OCT_NODE_LEAF) {
      EXPECT_EQ(n.leaf, last_column + 1);
      last_column = n.leaf;
    }
  }
}

void expect_hash_shape(const PackedLayout& p, std::uint32_t bucket) {
  const std::uint32_t slots = p.hash_params.slots;
  EXPECT_EQ(p.hash_params.bucket, bucket);
  ASSERT_GE(slots, 2u);
  for (std::uint32_t d = 2; d * d <= slots; ++d) ASSERT_NE(slots % d, 0u) << "m not prime";
  ASSERT_EQ(p.hash_nodes.size(), static_cast<std::size_t>(slots) * bucket);
  for (std::uint32_t s = 0; s < slots; ++s) {
    bool free_seen = false;
    for (std::uint32_t j = 0; j < bucket; ++j) {
      const OctHashNode& n = p.hash_nodes[static_cast<std::size_t>(s) * bucket + j];
      if (n.kind == OCT_NODE_INVALID) {
        free_seen = true;
        continue;
      }
      EXPECT_FALSE(free_seen) << "slot " << s << ": an entry after a free one is unreachable";
      EXPECT_EQ(n.key % slots, s);
    }
  }
}

// The sparse layout walked through the kernel's layout interface alongside the canonical tree:
// every node that holds primitives is reached once, with the canonical cube bit for bit (the
// kernel derives it from the parent's), its kind and its leaf list; empty children are not
// stored; the compact arrays hold nothing else.
void expect_sparse_walk_matches(const Scene& s, const CanonicalOctree& t, const PackedLayout& p) {
  ASSERT_EQ(p.layout, Layout::Sparse);
  EXPECT_EQ(p.sparse_params.node_count, p.sparse_nodes.size());
  EXPECT_EQ(p.sparse_params.prim_refs, t.leaf_prims.size()) << "no padding, no copies";
  const std::uint32_t largest =
      t.leaf_prims.empty() ? 0u : *std::max_element(t.leaf_prims.begin(), t.leaf_prims.end());
  const std::uint32_t narrow = p.sparse_params.ref_narrow;
  EXPECT_EQ(narrow, sparse_ref_narrow(largest));
  EXPECT_EQ(sparse_ref_capacity(p, narrow), t.leaf_prims.size());
  EXPECT_EQ(p.sparse_prims.size() + p.sparse_prims16.size() + p.sparse_prims8.size(),
            t.leaf_prims.size())
      << "references in one buffer only";
  for (std::size_t r = 0; r < t.leaf_prims.size(); ++r)
    ASSERT_EQ(sparse_ref_at(p, narrow, r), static_cast<std::int32_t>(t.leaf_prims[r]))
        << "reference " << r << " of " << t.leaf_prims.size() << ", " << (32u >> narrow) << "-bit";
  EXPECT_TRUE(p.linear_nodes.empty() && p.hash_nodes.empty() && p.leaf_matrix.empty());
  const HostKernelScene ks(s, p);
  const OctKernelGlobals* kg = ks.kg();
  OctNodeRef root{};
  ASSERT_TRUE(layout_root(kg, &root));
  EXPECT_EQ(root.handle, 0);
  std::vector<std::pair<std::size_t, OctNodeRef>> stack{{0, root}};
  std::set<int> handles;
  std::size_t stored = 0;
  while (!stack.empty()) {
    const auto [i, ref] = stack.back();
    stack.pop_back();
    ++stored;
    ASSERT_TRUE(handles.insert(ref.handle).second) << "two nodes at handle " << ref.handle;
    const OctreeNode& c = t.nodes[i];
    ASSERT_EQ(ref.kind, c.kind) << "key " << c.key;
    EXPECT_EQ(ref.box.x, c.centre.x);
    EXPECT_EQ(ref.box.y, c.centre.y);
    EXPECT_EQ(ref.box.z, c.centre.z);
    EXPECT_EQ(ref.box.w, c.half);
    if (c.kind == OCT_NODE_LEAF) {  // traversals read lists of leaves only
      std::vector<std::uint32_t> list;
      for (std::uint32_t k = 0;; ++k) {
        const int id = layout_leaf_prim(kg, &ref, k);
        if (id < 0) break;
        list.push_back(static_cast<std::uint32_t>(id));
      }
      EXPECT_EQ(list, leaf_list(t, c)) << "leaf key " << c.key;
    }
    for (std::uint32_t o = 0; o < 8; ++o) {
      OctNodeRef cn{};
      const bool found = layout_child(kg, &ref, o, &cn) != 0;
      const bool expected =
          c.kind == OCT_NODE_INTERNAL &&
          t.nodes[static_cast<std::size_t>(c.children[o])].kind != OCT_NODE_EMPTY_LEAF;
      ASSERT_EQ(found, expected) << "child " << o << " of key " << c.key;
      if (found) stack.emplace_back(static_cast<std::size_t>(c.children[o]), cn);
    }
  }
  EXPECT_EQ(stored, p.sparse_nodes.size()) << "stored nodes that no walk reaches";
  EXPECT_EQ(stored, t.nodes.size() - t.empty_leaves + (t.nodes[0].kind == OCT_NODE_EMPTY_LEAF));
  EXPECT_EQ(p.stats.nodes, stored);
  EXPECT_EQ(p.stats.leaf_refs, t.leaf_prims.size());
  // record + content box, references at their width
  EXPECT_EQ(p.stats.bytes, stored * 16 + t.leaf_prims.size() * (4u >> narrow));
  EXPECT_EQ(p.stats.bytes, sparse_layout_bytes(stored, t.leaf_prims.size(), largest));
  EXPECT_EQ(p.stats.depth, t.depth);
}

void check_all_layouts(const Scene& s, const CanonicalOctree& t, std::uint32_t bucket = 4) {
  LayoutLimits limits;
  limits.hash_bucket = bucket;
  {
    SCOPED_TRACE("linear");
    const PackedLayout p = pack_layout(t, Layout::Linear, limits);
    EXPECT_EQ(p.layout, Layout::Linear);
    expect_stats(t, p);
    expect_linear_shape(t, p);
    expect_walk_matches(s, t, p);
  }
  {
    SCOPED_TRACE("hash");
    const PackedLayout p = pack_layout(t, Layout::Hash, limits);
    EXPECT_EQ(p.layout, Layout::Hash);
    expect_stats(t, p);
    expect_hash_shape(p, bucket);
    expect_walk_matches(s, t, p);
  }
  {
    SCOPED_TRACE("sparse");
    expect_sparse_walk_matches(s, t, pack_layout(t, Layout::Sparse, limits));
  }
}

TEST(LayoutArithmetic, LinearIndicesAndMortonKeys) {
  for (std::uint32_t o = 0; o < 8; ++o) {
    EXPECT_EQ(linear_child_index(0u, o), 1u + o);  // the root's children are 1..8
    EXPECT_EQ(linear_child_index(1u, o), 9u + o);  // node 1's are 9..16
    EXPECT_EQ(linear_child_index(8u, o), 65u + o);
    EXPECT_EQ(morton_child_key(1u, o), 8u + o);
  }
  EXPECT_EQ(morton_child_key(morton_child_key(1u, 5u), 3u), 0b1101011u);
  // The deepest key the 32-bit Morton code holds: ten levels of octant 7 below the root's 1.
  std::uint32_t key = 1u, index = 0u;
  for (int level = 1; level <= OCT_MORTON_MAX_DEPTH; ++level) {
    key = morton_child_key(key, 7u);
    index = linear_child_index(index, 7u);
  }
  EXPECT_EQ(key, 0x7fffffffu);
  EXPECT_EQ(static_cast<std::uint64_t>(index) + 1, linear_node_count(OCT_MORTON_MAX_DEPTH));
  EXPECT_EQ(hash_slot(75u, 7u), 5u);
}

TEST(LayoutArithmetic, LinearSizes) {
  EXPECT_EQ(linear_node_count(0), 1u);
  EXPECT_EQ(linear_node_count(1), 9u);
  EXPECT_EQ(linear_node_count(3), 585u);
  EXPECT_EQ(linear_node_count(7), 2396745u);
  EXPECT_EQ(linear_node_count(10), 1227133513u);
  EXPECT_EQ(linear_layout_bytes(3, 64, 6), 585u * 32 + 64u * 6 * 4);
  EXPECT_EQ(linear_layout_bytes(7, 2097152, 6), 2396745ull * 32 + 2097152ull * 6 * 4);
}

TEST(ThesisAccounting, TableOne) {
  // Table 1: a full tree of height 7 has 262,144 internal nodes and 2,097,152 leaves in the
  // thesis's count, 2,359,296 in all.
  EXPECT_EQ(thesis_full_tree_nodes(7), 2359296u);
  EXPECT_EQ(thesis_full_tree_nodes(7) - (1ull << 21), 262144u);
  // Six indices per node would take 14,155,776; lists for leaves only take 2,359,296 +
  // 2,097,152 * 6 = 14,942,208.
  EXPECT_EQ(thesis_full_tree_nodes(7) * 6, 14155776u);
  EXPECT_EQ(thesis_index_memory(thesis_full_tree_nodes(7), 2097152, 6), 14942208u);
  // The thesis counts only the last internal level; the levels above it are what the linear
  // array also holds.
  EXPECT_EQ(linear_node_count(7) - thesis_full_tree_nodes(7), linear_node_count(5));
  EXPECT_EQ(thesis_full_tree_nodes(0), 1u);
  EXPECT_EQ(thesis_full_tree_nodes(1), 9u);
}

TEST(ThesisAccounting, SixtyFourFaceExample) {
  // Section 3.3.3: 64 faces in a tree of height 3 with 64 leaves, 56 empty leaves and 17 internal
  // nodes; full tree 512 plus 64 leaves * 6 = 896 indices, against 512 * 6 = 3,072. The thesis
  // takes the full tree as 8^3 = 512 here. The scene below builds a tree of exactly that shape
  // (see OctreeBuild.SixtyFourFaceExampleShape in test_octree.cpp).
  const Scene s = make_sixty_four_face_scene();
  const CanonicalOctree t = build_octree(s, OctreeParams{3, 1});
  ASSERT_EQ(t.leaves, 64u);
  ASSERT_EQ(t.empty_leaves, 56u);
  ASSERT_EQ(t.internal, 17u);
  EXPECT_EQ(thesis_index_memory(512, t.leaves, 6), 896u);
  EXPECT_EQ(512u * 6, 3072u);
  const PackedLayout lin = pack_layout(t, Layout::Linear, LayoutLimits{});
  EXPECT_EQ(lin.stats.nodes, 585u);  // the true full tree of height 3, root included
  EXPECT_EQ(lin.stats.used_nodes, 137u);
  EXPECT_EQ(lin.stats.matrix_entries, 64u);  // one row: at most one face per leaf here
  EXPECT_EQ(lin.stats.bytes, 585u * 32 + 64u * 4);
  const PackedLayout hash = pack_layout(t, Layout::Hash, LayoutLimits{});
  EXPECT_LT(hash.stats.nodes, lin.stats.nodes);
  check_all_layouts(s, t);
}

TEST(ThesisAccounting, FullTreeFillsTheLinearArray) {
  // One small sphere in each of the 512 level-3 cells: every node of the full tree exists.
  Scene s;
  for (int k = 0; k < 8; ++k)
    for (int j = 0; j < 8; ++j)
      for (int i = 0; i < 8; ++i)
        s.spheres.push_back(Sphere{glm::vec3(i + 0.5f, j + 0.5f, k + 0.5f), 0.3f, 0});
  s = with_material(s);
  const CanonicalOctree t = build_octree(s, OctreeParams{3, 1});
  ASSERT_EQ(t.leaves, 512u);
  EXPECT_EQ(t.empty_leaves, 0u);
  EXPECT_EQ(t.internal, 73u);
  EXPECT_EQ(t.nodes.size(), linear_node_count(3));
  // The thesis's 8^h + 8^(h-1): the leaves and the last internal level.
  std::uint64_t last_internal = 0;
  for (const OctreeNode& n : t.nodes) last_internal += n.level == 2 ? 1 : 0;
  EXPECT_EQ(t.leaves + last_internal, thesis_full_tree_nodes(3));
  const PackedLayout lin = pack_layout(t, Layout::Linear, LayoutLimits{});
  EXPECT_EQ(lin.stats.nodes, lin.stats.used_nodes);
  check_all_layouts(s, t);
}

TEST(Layouts, SoupsWalkLikeTheCanonicalTree) {
  for (std::uint32_t seed = 1; seed <= 3; ++seed) {
    SCOPED_TRACE(::testing::Message() << "seed " << seed);
    const Scene s = make_soup(400, seed);
    const CanonicalOctree t = build_octree(s, OctreeParams{static_cast<int>(4 + seed), 4});
    check_all_layouts(s, t);
  }
}

// A depth limit reached long before the leaf limit: leaves of dozens of primitives, which the
// deeper trees above never make (their largest leaves hold five or fewer).
TEST(Layouts, CrowdedLeavesWalkLikeTheCanonicalTree) {
  const Scene s = make_soup(400, 4);
  const CanonicalOctree t = build_octree(s, OctreeParams{2, 4});
  ASSERT_GT(t.max_leaf_prims, 16u) << "the scene no longer crowds its leaves";
  check_all_layouts(s, t);
}

// A scene far from the world origin: its cells are relative to the tree's origin, and the sparse
// layout's derived cubes must still equal the canonical ones bit for bit.
TEST(Layouts, FarSoupWalksLikeTheCanonicalTree) {
  Scene s = make_soup(400, 9, 0.5f);
  for (auto& v : s.vertices) v = v * 0.1f + glm::vec3(1.0e4f, -3.0e3f, 7.0e3f);
  const CanonicalOctree t = build_octree(s, OctreeParams{7, 2});
  ASSERT_NE(t.origin, glm::vec3(0.0f));
  check_all_layouts(s, t);
}

TEST(Layouts, ThesisCloudWalksLikeTheCanonicalTree) {
  const Scene s = make_cloud(2000, 5);
  const CanonicalOctree t = build_octree(s, OctreeParams{6, 1});
  check_all_layouts(s, t);
}

TEST(Layouts, SmallBucketsGrowTheTable) {
  // One entry per slot makes collisions overflow at once; the table must grow until every key
  // has a slot of its own and stay consistent.
  const Scene s = make_soup(300, 8);
  const CanonicalOctree t = build_octree(s, OctreeParams{6, 2});
  check_all_layouts(s, t, 1);
  const PackedLayout p = pack_layout(t, Layout::Hash, LayoutLimits{2ull << 30, 1});
  EXPECT_GE(p.hash_params.slots, t.nodes.size());
  check_all_layouts(s, t, 2);
  check_all_layouts(s, t, 16);
}

TEST(Layouts, SingleNodeTrees) {
  const CanonicalOctree empty = build_octree(Scene{}, OctreeParams{});
  check_all_layouts(Scene{}, empty);
  const PackedLayout lin = pack_layout(empty, Layout::Linear, LayoutLimits{});
  ASSERT_EQ(lin.linear_nodes.size(), 1u);
  EXPECT_EQ(lin.linear_nodes[0].kind, OCT_NODE_EMPTY_LEAF);
  EXPECT_EQ(lin.matrix_params.columns, 0u);
  EXPECT_EQ(lin.matrix_params.rows, 1u);

  const Scene s = make_soup(5, 2);
  const CanonicalOctree leaf = build_octree(s, OctreeParams{6, 8});
  ASSERT_EQ(leaf.nodes.size(), 1u);
  check_all_layouts(s, leaf);
}

TEST(Layouts, ExhaustiveHasNoNodes) {
  const Scene s = make_soup(100, 4);
  const CanonicalOctree t = build_octree(s, OctreeParams{5, 4});
  const PackedLayout p = pack_layout(t, Layout::Exhaustive, LayoutLimits{});
  EXPECT_EQ(p.layout, Layout::Exhaustive);
  EXPECT_TRUE(p.linear_nodes.empty());
  EXPECT_TRUE(p.hash_nodes.empty());
  EXPECT_TRUE(p.leaf_matrix.empty());
  EXPECT_EQ(p.stats.bytes, 0u);
  EXPECT_EQ(p.root_box.x, t.centre.x);
  EXPECT_EQ(p.root_box.y, t.centre.y);
  EXPECT_EQ(p.root_box.z, t.centre.z);
  EXPECT_EQ(p.root_box.w, t.half);
}

std::string mib_text(std::uint64_t bytes) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.1f MiB", static_cast<double>(bytes) / (1024.0 * 1024.0));
  return buf;
}

TEST(Layouts, OversizedLinearLayoutIsRefusedWithItsSize) {
  const Scene s = make_soup(200, 6);
  const CanonicalOctree t = build_octree(s, OctreeParams{5, 2});
  const std::uint64_t need = linear_layout_bytes(t.depth, t.leaves, std::max(1u, t.max_leaf_prims));
  LayoutLimits small;
  small.max_bytes = need - 1;
  try {
    pack_layout(t, Layout::Linear, small);
    ADD_FAILURE() << "no error";
  } catch (const OptionError&) {
    ADD_FAILURE() << "a size refusal is not an option error";
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(mib_text(need)), std::string::npos) << msg;
    EXPECT_NE(msg.find(mib_text(small.max_bytes)), std::string::npos) << msg;
    EXPECT_NE(msg.find("--max-depth"), std::string::npos) << msg;
    EXPECT_NE(msg.find("--layout hash"), std::string::npos) << msg;
  }
  small.max_bytes = need;
  EXPECT_NO_THROW(pack_layout(t, Layout::Linear, small));
  // The hash layout of the same tree fits well under the linear one.
  EXPECT_LT(pack_layout(t, Layout::Hash, LayoutLimits{}).stats.bytes, need);
}

TEST(Layouts, DepthTenLinearIsRefusedBeforeAllocating) {
  // Two tiny spheres close together need the full depth to be told apart; the linear array for
  // depth 10 would be about 37 GiB, which the default 2 GiB limit refuses without trying.
  Scene s;
  s.spheres = {Sphere{glm::vec3(0.0f), 1e-4f, 0}, Sphere{glm::vec3(1.0f), 1e-4f, 0},
               Sphere{glm::vec3(0.5f, 0.5f, 0.5f), 1e-5f, 0},
               Sphere{glm::vec3(0.50002f, 0.5f, 0.5f), 1e-5f, 0}};
  s = with_material(s);
  const CanonicalOctree t = build_octree(s, OctreeParams{10, 1});
  ASSERT_EQ(t.depth, 10);
  const std::uint64_t need = linear_layout_bytes(10, t.leaves, std::max(1u, t.max_leaf_prims));
  EXPECT_GT(need, 36ull << 30);
  try {
    pack_layout(t, Layout::Linear, LayoutLimits{});
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(mib_text(need)), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("2048.0 MiB"), std::string::npos) << e.what();
  }
  check_all_layouts(s, build_octree(s, OctreeParams{4, 1}));
  const PackedLayout hash = pack_layout(t, Layout::Hash, LayoutLimits{});
  EXPECT_LT(hash.stats.bytes, 1u << 20);
}

// The leaf references take the narrowest width that holds the largest: 8 bits up to id 255, 16
// up to 65535, 32 above, each side of both edges; the walk reads every leaf's list back
// (expect_sparse_walk_matches).
TEST(Layouts, SparseReferenceWidthFollowsTheLargestId) {
  EXPECT_EQ(sparse_ref_narrow(0u), 2u);
  EXPECT_EQ(sparse_ref_narrow(255u), 2u);
  EXPECT_EQ(sparse_ref_narrow(256u), 1u);
  EXPECT_EQ(sparse_ref_narrow(65535u), 1u);
  EXPECT_EQ(sparse_ref_narrow(65536u), 0u);
  for (const auto& [points, k] : std::vector<std::pair<std::uint32_t, std::uint32_t>>{
           {255, 2}, {256, 2}, {257, 1}, {65536, 1}, {65537, 0}}) {
    const Scene s = make_cloud(points, 7);
    const CanonicalOctree t = build_octree(s, OctreeParams{5, 4});
    const PackedLayout p = pack_layout(t, Layout::Sparse, LayoutLimits{});
    EXPECT_EQ(p.sparse_params.ref_narrow, k) << points << " points";
    expect_sparse_walk_matches(s, t, p);
  }
}

TEST(Layouts, SparseTooLargeIsRefusedWithItsSize) {
  const Scene s = make_cloud(2000, 41);
  const CanonicalOctree t = build_octree(s, OctreeParams{7, 1});
  const std::uint64_t need =
      sparse_layout_bytes(t.nodes.size() - t.empty_leaves, t.leaf_prims.size(), 1999u);
  LayoutLimits small;
  small.max_bytes = need - 1;
  try {
    pack_layout(t, Layout::Sparse, small);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("the sparse layout"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(mib_text(need)), std::string::npos) << e.what();
  }
  small.max_bytes = need;
  EXPECT_EQ(pack_layout(t, Layout::Sparse, small).stats.bytes, need);
}

TEST(Layouts, NamesRoundTrip) {
  for (Layout l : all_layouts()) EXPECT_EQ(parse_layout(layout_name(l)), l);
  EXPECT_EQ(all_layouts().size(), 4u);
  for (Traversal tr : all_traversals()) EXPECT_EQ(parse_traversal(traversal_name(tr)), tr);
  EXPECT_STREQ(layout_name(Layout::Sparse), "sparse");
  EXPECT_STREQ(traversal_name(Traversal::Ordered), "ordered");
  EXPECT_FALSE(traversal_supports(Layout::Sparse, Traversal::Bfs));
  EXPECT_TRUE(traversal_supports(Layout::Sparse, Traversal::Ordered));
  EXPECT_TRUE(traversal_supports(Layout::Hash, Traversal::Bfs));
  EXPECT_STREQ(layout_name(Layout::Exhaustive), "exhaustive");
  EXPECT_STREQ(layout_name(Layout::Linear), "linear");
  EXPECT_STREQ(layout_name(Layout::Hash), "hash");
  EXPECT_STREQ(traversal_name(Traversal::Bfs), "bfs");
  EXPECT_EQ(parse_traversal("bfs"), Traversal::Bfs);
  try {
    parse_layout("sparse-ish");
    ADD_FAILURE() << "no error";
  } catch (const OptionError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind("--layout:", 0), 0u) << msg;
    EXPECT_NE(msg.find("expected exhaustive, linear, hash or sparse"), std::string::npos) << msg;
  }
  try {
    parse_traversal("dfs");
    ADD_FAILURE() << "no error";
  } catch (const OptionError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("--traversal:", 0), 0u) << e.what();
  }
}

TEST(Layouts, BfsQueueBound) {
  // 9 * 2^(depth-2) - 4 queued internal nodes at most: 572 at depth 8, 1148 at depth 9.
  for (int d = 0; d <= 8; ++d) EXPECT_TRUE(bfs_queue_fits(d)) << d;
  EXPECT_FALSE(bfs_queue_fits(9));
  EXPECT_FALSE(bfs_queue_fits(10));
  EXPECT_EQ(OCT_BFS_QUEUE_SIZE, 1024);
}

}  // namespace
}  // namespace octrace
