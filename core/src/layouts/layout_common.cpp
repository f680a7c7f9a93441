// What the layout conversions share (layout_internal.h), the layout and traversal names, the
// thesis's size accounting, the BFS queue bound, and pack_layout, which hands the canonical octree
// to the one conversion of the chosen layout (linear_layout.cpp, hash_layout.cpp,
// sparse_layout.cpp).

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "layout_internal.h"
#include "octrace/error.h"
#include "octrace/host_kernel.h"
#include "octrace/octree_layout.h"

namespace octrace {

namespace layout_detail {

std::uint64_t pow8(int e) {
  // 8^21 = 2^63 is the largest power that fits; anything beyond saturates so that size checks
  // refuse it instead of wrapping around.
  if (e < 0) return 0;
  if (e > 21) return kSaturated;
  return std::uint64_t{1} << (3 * e);
}

std::uint64_t sat_add(std::uint64_t a, std::uint64_t b) {
  return a > kSaturated - b ? kSaturated : a + b;
}

std::uint64_t sat_mul(std::uint64_t a, std::uint64_t b) {
  return (a != 0 && b > kSaturated / a) ? kSaturated : a * b;
}

double mib(std::uint64_t bytes) { return static_cast<double>(bytes) / (1024.0 * 1024.0); }

std::vector<std::int32_t> leaf_columns(const CanonicalOctree& tree) {
  std::vector<std::int32_t> cols(tree.nodes.size(), -1);
  std::int32_t next = 0;
  for (std::size_t i = 0; i < tree.nodes.size(); ++i)
    if (tree.nodes[i].kind == OCT_NODE_LEAF) cols[i] = next++;
  return cols;
}

std::uint32_t leaf_rows_of(const CanonicalOctree& tree) {
  return std::max<std::uint32_t>(1u, tree.max_leaf_prims);
}

void fill_matrix(const CanonicalOctree& tree, const std::vector<std::int32_t>& cols,
                 PackedLayout& out) {
  const std::uint32_t rows = leaf_rows_of(tree);
  const std::uint32_t columns = static_cast<std::uint32_t>(tree.leaves);
  out.matrix_params.rows = rows;
  out.matrix_params.columns = columns;
  out.leaf_matrix.assign(static_cast<std::size_t>(rows) * columns, -1);
  for (std::size_t i = 0; i < tree.nodes.size(); ++i) {
    const OctreeNode& n = tree.nodes[i];
    if (n.kind != OCT_NODE_LEAF) continue;
    for (std::uint32_t r = 0; r < n.prim_count; ++r)
      out.leaf_matrix[static_cast<std::size_t>(r) * columns + static_cast<std::size_t>(cols[i])] =
          static_cast<std::int32_t>(tree.leaf_prims[n.first_prim + r]);
  }
}

void fill_stats(const CanonicalOctree& tree, std::uint64_t records, PackedLayout& out) {
  LayoutStats& s = out.stats;
  s.nodes = records;
  s.used_nodes = tree.nodes.size();
  s.leaves = tree.leaves;
  s.empty_leaves = tree.empty_leaves;
  s.internal = tree.internal;
  s.leaf_refs = tree.leaf_prims.size();
  s.matrix_entries = out.leaf_matrix.size();
  s.bytes = s.nodes * kNodeBytes + s.matrix_entries * kMatrixEntryBytes;
  s.depth = tree.depth;
}

}  // namespace layout_detail

using namespace layout_detail;

const char* layout_name(Layout l) {
  switch (l) {
    case Layout::Exhaustive:
      return "exhaustive";
    case Layout::Linear:
      return "linear";
    case Layout::Hash:
      return "hash";
    case Layout::Sparse:
      return "sparse";
  }
  return "unknown";
}

const char* traversal_name(Traversal t) {
  switch (t) {
    case Traversal::Bfs:
      return "bfs";
    case Traversal::Ordered:
      return "ordered";
  }
  return "unknown";
}

Layout parse_layout(const std::string& s) {
  for (Layout l : all_layouts())
    if (s == layout_name(l)) return l;
  throw OptionError(
      "--layout",
      fmt::format("unknown layout '{}': expected exhaustive, linear, hash or sparse", s));
}

Traversal parse_traversal(const std::string& s) {
  for (Traversal t : all_traversals())
    if (s == traversal_name(t)) return t;
  throw OptionError("--traversal",
                    fmt::format("unknown traversal '{}': expected bfs or ordered", s));
}

std::vector<Layout> all_layouts() {
  return {Layout::Exhaustive, Layout::Linear, Layout::Hash, Layout::Sparse};
}

std::vector<Traversal> all_traversals() { return {Traversal::Bfs, Traversal::Ordered}; }

bool traversal_supports(Layout layout, Traversal traversal) {
  return !(layout == Layout::Sparse && traversal == Traversal::Bfs);
}

std::vector<std::pair<Layout, Traversal>> layout_traversal_pairs() {
  std::vector<std::pair<Layout, Traversal>> v;
  for (Layout l : all_layouts())
    for (Traversal t : all_traversals()) {
      if (!traversal_supports(l, t)) continue;
      if (l == Layout::Exhaustive && t != Traversal::Bfs) continue;
      v.emplace_back(l, t);
    }
  return v;
}

std::uint64_t linear_node_count(int depth) {
  if (depth < 0) return 0;
  const std::uint64_t p = pow8(depth + 1);
  return p == kSaturated ? kSaturated : (p - 1) / 7;
}

std::uint64_t linear_layout_bytes(int depth, std::uint64_t leaves, std::uint32_t leaf_rows) {
  return sat_add(sat_mul(linear_node_count(depth), kNodeBytes),
                 sat_mul(sat_mul(leaves, leaf_rows), kMatrixEntryBytes));
}

std::uint32_t sparse_ref_narrow(std::uint32_t largest) {
  return largest <= 0xffu ? 2u : largest <= 0xffffu ? 1u : 0u;
}

std::uint64_t sparse_layout_bytes(std::uint64_t nodes, std::uint64_t refs,
                                  std::uint32_t largest_ref) {
  return sat_add(sat_mul(nodes, sizeof(OctSparseNode) + sizeof(OctSparseBounds)),
                 sat_mul(refs, sizeof(std::int32_t) >> sparse_ref_narrow(largest_ref)));
}

// The thesis writes the full tree of height h as 8^h leaves plus 8^(h-1) internal nodes, which
// counts only the last internal level: the true count, (8^(h+1) - 1) / 7 = linear_node_count(h),
// also has the levels above (2,396,745 against the thesis's 2,359,296 for h = 7). This function
// reproduces the thesis's figure so that Table 1 can be checked; sizes use linear_node_count.
std::uint64_t thesis_full_tree_nodes(int h) {
  if (h < 0) return 0;
  if (h == 0) return 1;
  return sat_add(pow8(h), pow8(h - 1));
}

// Memory in indices with per-leaf lists only (section 3.3.3): one index per node of the full tree
// plus `rows` indices per leaf.
std::uint64_t thesis_index_memory(std::uint64_t full_tree, std::uint64_t leaves,
                                  std::uint32_t rows) {
  return sat_add(full_tree, sat_mul(leaves, rows));
}

PackedLayout pack_layout(const CanonicalOctree& tree, Layout layout, const LayoutLimits& limits) {
  PackedLayout out;
  out.layout = layout;
  out.root_box = float4{tree.centre.x, tree.centre.y, tree.centre.z, tree.half};
  out.root_origin = float4{tree.origin.x, tree.origin.y, tree.origin.z, 0.0f};
  out.max_depth = tree.depth;
  switch (layout) {
    case Layout::Exhaustive:
      // No structure: the kernel tests every primitive. Only the root cube is passed on.
      out.max_depth = 0;
      return out;
    case Layout::Linear:
      layout_detail::pack_linear(tree, limits, out);
      return out;
    case Layout::Hash:
      layout_detail::pack_hash(tree, limits, out);
      return out;
    case Layout::Sparse:
      layout_detail::pack_sparse(tree, limits, out);
      return out;
  }
  throw Error(fmt::format("unknown layout {}", static_cast<std::uint32_t>(layout)));
}

// The BFS queue holds internal nodes only (leaves are tested when met), and it is first in, first
// out, so at any moment it holds the not yet expanded nodes of one level l plus the children
// already queued at level l + 1. A line crosses at most 3n - 2 cells of an n x n x n grid (it
// enters a new cell only by crossing one of the 3(n - 1) inner planes), and level l is a 2^l grid,
// so the frontier is at most (3 * 2^l - 2) + (3 * 2^(l+1) - 2). Internal nodes exist only above
// the deepest level, so l + 1 <= depth - 1, and the worst case is
//   (3 * 2^(depth-2) - 2) + (3 * 2^(depth-1) - 2) = 9 * 2^(depth-2) - 4,
// 572 for depth 8 and 1148 for depth 9 against a queue of 1024. The argument is for a ray in
// general position; one that runs exactly along grid planes or through grid vertices can touch
// more closed cells, and the kernel flags that case (OCT_PIXEL_QUEUE_OVERFLOW) instead of dropping
// nodes silently.
bool bfs_queue_fits(int depth) {
  if (depth <= 1) return true;  // the root is never queued and its children are leaves
  if (depth > 30) return false;
  const std::uint64_t frontier = 9ull * (std::uint64_t{1} << (depth - 2)) - 4ull;
  return frontier <= static_cast<std::uint64_t>(OCT_BFS_QUEUE_SIZE);
}

}  // namespace octrace
