// The sparse layout (core/kernel/octree/sparse/format.h) from the canonical octree: every node
// that holds primitives, in canonical (breadth-first) order, so that the stored children of a node
// stay contiguous and in octant order; empty leaves are dropped and their parents' child masks say
// so. Leaf lists are copied into one compact array. Refused before allocation when it would not
// fit.
//
// Two writers give the same bytes: pack_sparse from a CanonicalOctree (pack_layout), and
// build_sparse_layout straight from the builder's levels (octree_levels.h), which are the canonical
// tree's nodes level by level before build_octree writes them out; prepare_run takes the second
// and skips the canonical tree's 68 bytes per node. tests/test_sparse_fused.cpp compares the two.
// Both fill their buffers in blocks of nodes: each block counts its stored nodes, the counts are
// summed in order, and each block then numbers its own from its sum on, so the result does not
// depend on the thread count.
#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <array>
#include <limits>
#include <utility>

#include "../octree_levels.h"
#include "../parallel_fill.h"
#include "layout_internal.h"
#include "octrace/error.h"
#include "octrace/host_kernel.h"

namespace octrace {

namespace layout_detail {

namespace {

// A node's record and its content box (prepare_scene adds the boxes: sparse_bounds.cpp).
constexpr std::uint64_t kSparseNodeBytes = sizeof(OctSparseNode) + sizeof(OctSparseBounds);
static_assert(kSparseNodeBytes == 16);

// Nodes numbered per block of this many.
constexpr std::size_t kBlock = 4 * kFillGrain;

// The root is always stored, even as an empty leaf, so that a tree always has one node.
bool stored(const CanonicalOctree& tree, std::size_t i) {
  return i == 0 || tree.nodes[i].kind != OCT_NODE_EMPTY_LEAF;
}

// The largest of the first `refs` leaf references (0 for none), which sets their width.
template <class Ids>
std::uint32_t largest_ref(const Ids& ids, std::size_t refs) {
  const auto max_of = [&](std::size_t b, std::size_t e, std::uint32_t m) {
    for (std::size_t r = b; r < e; ++r) m = std::max(m, static_cast<std::uint32_t>(ids[r]));
    return m;
  };
  if (refs < 2 * kFillGrain) return max_of(0, refs, 0u);
  return tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, refs, kFillGrain), 0u,
      [&](const tbb::blocked_range<std::size_t>& r, std::uint32_t m) {
        return max_of(r.begin(), r.end(), m);
      },
      [](std::uint32_t a, std::uint32_t b) { return std::max(a, b); });
}

// Refuses the layout, naming its size, before anything is allocated. Node indices are 32-bit and
// primitive offsets are signed 32-bit in the kernel.
std::uint64_t checked_bytes(std::uint64_t tree_nodes, std::uint64_t count, std::uint64_t refs,
                            std::uint32_t largest, const LayoutLimits& limits) {
  const std::uint64_t bytes = sparse_layout_bytes(count, refs, largest);
  if (bytes > limits.max_bytes || count > std::numeric_limits<std::uint32_t>::max() ||
      refs > static_cast<std::uint64_t>(std::numeric_limits<std::int32_t>::max()))
    throw Error(fmt::format(
        "the sparse layout for {} octree nodes needs {:.1f} MiB ({} nodes x {} bytes plus {} leaf "
        "references x {} bytes), over the limit of {:.1f} MiB; use a smaller --max-depth or a "
        "larger --max-prims-per-leaf",
        tree_nodes, mib(bytes), count, kSparseNodeBytes, refs, 4u >> sparse_ref_narrow(largest),
        mib(limits.max_bytes)));
  return bytes;
}

// The leaf references, as the kernel reads them: in the buffer of the narrowest width that holds
// the largest (format.h); the other two keep one entry (prepare_scene's never_empty).
template <class T, class Ids>
void fill_refs(const Ids& ids, std::size_t refs, HostBuffer<T>& out) {
  out = sized_for_filling<T>(refs);
  for_blocks(refs, [&](std::size_t r) { out[r] = static_cast<T>(ids[r]); });
}

template <class Ids>
void copy_refs(const Ids& ids, std::size_t refs, std::uint32_t largest, PackedLayout& out) {
  const std::uint32_t narrow = sparse_ref_narrow(largest);
  out.sparse_params.ref_narrow = narrow;
  if (narrow == 0)
    fill_refs(ids, refs, out.sparse_prims);
  else if (narrow == 1)
    fill_refs(ids, refs, out.sparse_prims16);
  else
    fill_refs(ids, refs, out.sparse_prims8);
}

// The references' checks and copy, before the nodes are written: the layout's bytes.
template <class Ids>
std::uint64_t place_refs(const Ids& ids, std::uint64_t tree_nodes, std::uint64_t count,
                         const LayoutLimits& limits, PackedLayout& out) {
  const auto refs = static_cast<std::size_t>(ids.size());
  const std::uint32_t largest = largest_ref(ids, refs);
  const std::uint64_t bytes = checked_bytes(tree_nodes, count, refs, largest, limits);
  copy_refs(ids, refs, largest, out);
  return bytes;
}

// A stored internal node's record, given the kinds of its eight children (stored when not empty,
// which a child never is at index 0) and their sparse indices.
template <class Kind, class Index>
OctSparseNode internal_record(const Kind& child_kind, const Index& child_index) {
  OctSparseNode s{0u, 0u};
  for (std::uint32_t o = 0; o < 8u; ++o) {
    if (child_kind(o) == OCT_NODE_EMPTY_LEAF) continue;
    if (s.meta == 0) s.first = child_index(o);
    s.meta |= 1u << o;
  }
  return s;
}

OctSparseNode leaf_record(std::int32_t kind, std::uint32_t first, std::uint32_t count) {
  return kind == OCT_NODE_LEAF ? OctSparseNode{OCT_SPARSE_LEAF_BIT | count, first}
                               : OctSparseNode{OCT_SPARSE_LEAF_BIT, 0u};
}

void set_stats(std::uint64_t count, std::uint64_t refs, std::uint64_t bytes, std::uint64_t leaves,
               std::uint64_t empty_leaves, std::uint64_t internal, int depth, PackedLayout& out) {
  out.sparse_params.node_count = static_cast<std::uint32_t>(count);
  out.sparse_params.prim_refs = static_cast<std::uint32_t>(refs);
  LayoutStats& st = out.stats;
  st.nodes = count;
  st.used_nodes = count;
  st.leaves = leaves;
  st.empty_leaves = empty_leaves;  // in the tree; not stored
  st.internal = internal;
  st.leaf_refs = refs;
  st.matrix_entries = 0;
  st.bytes = bytes;
  st.depth = depth;
}

// A block of one level's nodes (a CanonicalOctree is one level here): its range, and the index of
// its first stored node once the blocks' counts are summed.
struct NodeRange {
  std::size_t level = 0, begin = 0, end = 0;
  std::uint64_t first = 0;
};

void add_ranges(std::size_t level, std::size_t size, std::vector<NodeRange>& ranges) {
  for (std::size_t b = 0; b < size; b += kBlock)
    ranges.push_back(NodeRange{level, b, std::min(size, b + kBlock), 0});
}

// Runs f(k) for every range, on TBB's threads when there are at least two full blocks of nodes in
// all. A small tree has one short range per level, and handing those to TBB cost more than
// writing them (the teapot's packing: a tenth of its build).
template <class F>
void for_ranges(const std::vector<NodeRange>& ranges, const F& f) {
  std::size_t nodes = 0;
  for (const NodeRange& r : ranges) nodes += r.end - r.begin;
  if (nodes < 2 * kBlock) {
    for (std::size_t k = 0; k < ranges.size(); ++k) f(k);
    return;
  }
  for_blocks(ranges.size(), f, 1);
}

// Numbers the stored nodes: after this, ranges[k].first is the sparse index of range k's first
// stored node; returns how many are stored.
template <class Stored>
std::uint64_t number_ranges(std::vector<NodeRange>& ranges, const Stored& is_stored) {
  for_ranges(ranges, [&](std::size_t k) {
    NodeRange& r = ranges[k];
    r.first = 0;
    for (std::size_t i = r.begin; i < r.end; ++i) r.first += is_stored(r.level, i);
  });
  std::uint64_t count = 0;
  for (NodeRange& r : ranges) r.first = std::exchange(count, count + r.first);
  return count;
}

}  // namespace

void pack_sparse(const CanonicalOctree& tree, const LayoutLimits& limits, PackedLayout& out) {
  const std::size_t nodes = tree.nodes.size();
  std::vector<NodeRange> ranges;
  add_ranges(0, nodes, ranges);
  const std::uint64_t count =
      number_ranges(ranges, [&](std::size_t, std::size_t i) { return stored(tree, i); });
  HostBuffer<std::uint32_t> index = sized_for_filling<std::uint32_t>(nodes);
  for_ranges(ranges, [&](std::size_t k) {
    std::uint64_t c = ranges[k].first;
    for (std::size_t i = ranges[k].begin; i < ranges[k].end; ++i)
      index[i] = stored(tree, i) ? static_cast<std::uint32_t>(c++) : 0u;
  });
  const std::uint64_t refs = tree.leaf_prims.size();
  const std::uint64_t bytes = place_refs(tree.leaf_prims, nodes, count, limits, out);
  out.sparse_nodes = sized_for_filling<OctSparseNode>(static_cast<std::size_t>(count));
  for_blocks(nodes, [&](std::size_t i) {
    if (!stored(tree, i)) return;
    const OctreeNode& n = tree.nodes[i];
    const auto child = [&](std::uint32_t o) { return static_cast<std::size_t>(n.children[o]); };
    out.sparse_nodes[index[i]] =
        n.kind == OCT_NODE_INTERNAL
            ? internal_record([&](std::uint32_t o) { return tree.nodes[child(o)].kind; },
                              [&](std::uint32_t o) { return index[child(o)]; })
            : leaf_record(n.kind, n.first_prim, n.prim_count);
  });
  set_stats(count, refs, bytes, tree.leaves, tree.empty_leaves, tree.internal, tree.depth, out);
}

namespace {

// pack_sparse_levels for a tree of fewer than 2 * kBlock nodes, on this thread: one pass counts
// the stored nodes of each level, and one writes them. A level's stored nodes are the non-empty
// children of the level above's internal nodes, in order, so a counter running over those
// children gives each internal node the sparse index of its first stored child, without the
// per-node index arrays that the blocks below need (a third of a small tree's packing).
void pack_sparse_levels_serial(const Levels& levels, std::uint64_t nodes,
                               const LayoutLimits& limits, PackedLayout& out) {
  const auto& lv = levels.nodes;
  std::vector<std::uint64_t> stored(lv.size(), 0);
  std::uint64_t leaves = 0, empty = 0, internal = 0, count = 0;
  for (std::size_t d = 0; d < lv.size(); ++d) {
    for (std::size_t i = 0; i < lv[d].size(); ++i) {
      const std::int32_t kind = lv[d][i].kind;
      leaves += kind == OCT_NODE_LEAF;
      empty += kind == OCT_NODE_EMPTY_LEAF;
      internal += kind == OCT_NODE_INTERNAL;
      stored[d] += (d == 0 && i == 0) || kind != OCT_NODE_EMPTY_LEAF;
    }
    count += stored[d];
  }
  const std::uint64_t refs = levels.leaf_prims.size();
  const std::uint64_t bytes = place_refs(levels.leaf_prims, nodes, count, limits, out);
  out.sparse_nodes = sized_for_filling<OctSparseNode>(static_cast<std::size_t>(count));
  std::uint64_t at = 0;
  for (std::size_t d = 0; d < lv.size(); ++d) {
    auto child_at = static_cast<std::uint32_t>(at + stored[d]);  // the next level's next node
    for (std::size_t i = 0; i < lv[d].size(); ++i) {
      const LevelNode& n = lv[d][i];
      if (n.kind == OCT_NODE_INTERNAL) {
        out.sparse_nodes[at++] =
            internal_record([&](std::uint32_t o) { return lv[d + 1][n.first_child + o].kind; },
                            [&](std::uint32_t) { return child_at; });
        for (std::uint32_t o = 0; o < 8u; ++o)
          child_at += lv[d + 1][n.first_child + o].kind != OCT_NODE_EMPTY_LEAF;
      } else if ((d == 0 && i == 0) || n.kind != OCT_NODE_EMPTY_LEAF) {
        out.sparse_nodes[at++] = leaf_record(n.kind, n.begin, n.count);
      }
    }
  }
  set_stats(count, refs, bytes, leaves, empty, internal, static_cast<int>(lv.size()) - 1, out);
}

}  // namespace

// The same from the levels: a node's sparse index is its range's first plus the stored nodes
// before it in the range, so each range writes its own nodes, and an internal node finds its
// children's indices the same way in the next level.
void pack_sparse_levels(const Levels& levels, const LayoutLimits& limits, PackedLayout& out) {
  const auto& lv = levels.nodes;
  std::uint64_t all_nodes = 0;
  for (const auto& level : lv) all_nodes += level.size();
  if (all_nodes < 2 * kBlock) return pack_sparse_levels_serial(levels, all_nodes, limits, out);
  const auto is_stored = [&](std::size_t d, std::size_t i) {
    return (d == 0 && i == 0) || lv[d][i].kind != OCT_NODE_EMPTY_LEAF;
  };
  std::vector<NodeRange> ranges;
  std::vector<std::size_t> first_range(lv.size() + 1, 0);
  std::uint64_t nodes = 0;
  for (std::size_t d = 0; d < lv.size(); ++d) {
    first_range[d] = ranges.size();
    add_ranges(d, lv[d].size(), ranges);
    nodes += lv[d].size();
  }
  first_range[lv.size()] = ranges.size();
  const std::uint64_t count = number_ranges(ranges, is_stored);
  // Per level, the sparse index of each stored node (0 for the others).
  std::vector<HostBuffer<std::uint32_t>> index(lv.size());
  for (std::size_t d = 0; d < lv.size(); ++d)
    index[d] = sized_for_filling<std::uint32_t>(lv[d].size());
  std::vector<std::array<std::uint64_t, 3>> kinds(ranges.size());  // leaves, empty, internal
  for_ranges(ranges, [&](std::size_t k) {
    const NodeRange& r = ranges[k];
    std::uint64_t c = r.first;
    kinds[k] = {0, 0, 0};
    for (std::size_t i = r.begin; i < r.end; ++i) {
      const std::int32_t kind = lv[r.level][i].kind;
      ++kinds[k][kind == OCT_NODE_LEAF ? 0 : kind == OCT_NODE_EMPTY_LEAF ? 1 : 2];
      index[r.level][i] = is_stored(r.level, i) ? static_cast<std::uint32_t>(c++) : 0u;
    }
  });
  std::uint64_t leaves = 0, empty = 0, internal = 0;
  for (const auto& k : kinds) {
    leaves += k[0];
    empty += k[1];
    internal += k[2];
  }
  const std::uint64_t refs = levels.leaf_prims.size();
  const std::uint64_t bytes = place_refs(levels.leaf_prims, nodes, count, limits, out);
  out.sparse_nodes = sized_for_filling<OctSparseNode>(static_cast<std::size_t>(count));
  for_ranges(ranges, [&](std::size_t k) {
    const NodeRange& r = ranges[k];
    const std::size_t d = r.level;
    for (std::size_t i = r.begin; i < r.end; ++i) {
      if (!is_stored(d, i)) continue;
      const LevelNode& n = lv[d][i];
      out.sparse_nodes[index[d][i]] =
          n.kind == OCT_NODE_INTERNAL
              ? internal_record([&](std::uint32_t o) { return lv[d + 1][n.first_child + o].kind; },
                                [&](std::uint32_t o) { return index[d + 1][n.first_child + o]; })
              : leaf_record(n.kind, n.begin, n.count);
    }
  });
  set_stats(count, refs, bytes, leaves, empty, internal, static_cast<int>(lv.size()) - 1, out);
}

}  // namespace layout_detail

PackedLayout build_sparse_layout(const Scene& scene, const OctreeParams& params,
                                 const LayoutLimits& limits, const OctreeBuildOptions& options,
                                 int* build_threads) {
  validate_octree_params(params);
  if (scene.prim_count() == 0) {
    const CanonicalOctree tree = build_octree(scene, params, options);
    if (build_threads != nullptr) *build_threads = tree.build_threads;
    return pack_layout(tree, Layout::Sparse, limits);
  }
  PackedLayout out;
  out.layout = Layout::Sparse;
  build_octree_levels(scene, params, options, [&](const Levels& levels, const LevelsFrame& f) {
    out.root_box = float4{f.centre.x, f.centre.y, f.centre.z, f.half};
    out.root_origin = float4{f.origin.x, f.origin.y, f.origin.z, 0.0f};
    out.max_depth = static_cast<int>(levels.nodes.size()) - 1;
    layout_detail::pack_sparse_levels(levels, limits, out);
    if (build_threads != nullptr) *build_threads = f.threads;
  });
  return out;
}

}  // namespace octrace
