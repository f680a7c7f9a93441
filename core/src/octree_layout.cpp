// Conversion of the canonical octree into the device layouts (thesis sections 3.3.2 and 3.3.3):
// the shared OctNode records placed by the linear index rule or the Morton hash, plus the leaf
// primitive matrix of Figure 12.

#include "octrace/octree_layout.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "octrace/error.h"

// The packers place nodes with the kernel's own index rules (linear_child_index, morton_child_key,
// hash_slot) and size-check against its BFS queue, so that host and device cannot disagree about
// where a node lives. The headers read buffers through oct_fetch; plain loads, as on the TBB
// backend.
#include "kernel/kernel_globals.h"
#define oct_fetch(kg, buffer, index) ((kg)->buffer[(index)])
#include "kernel/math.h"
#include "kernel/ray.h"
#include "kernel/intersect_box.h"
#include "kernel/intersect_triangle.h"
#include "kernel/intersect_sphere.h"
#include "kernel/primitives.h"
#include "kernel/layout_linear.h"
#include "kernel/layout_hash.h"
#include "kernel/layout.h"
#include "kernel/traverse_bfs.h"

namespace octrace {

namespace {

constexpr std::uint64_t kNodeBytes = sizeof(OctNode);
constexpr std::uint64_t kMatrixEntryBytes = sizeof(std::int32_t);
constexpr std::uint64_t kSaturated = std::numeric_limits<std::uint64_t>::max();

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

bool is_prime(std::uint64_t n) {
  if (n < 2) return false;
  if (n % 2 == 0) return n == 2;
  for (std::uint64_t d = 3; d * d <= n; d += 2)
    if (n % d == 0) return false;
  return true;
}

std::uint64_t next_prime(std::uint64_t n) {
  while (!is_prime(n)) ++n;
  return n;
}

OctNode invalid_node() {
  OctNode n;
  n.box = float4{0.0f, 0.0f, 0.0f, 0.0f};
  n.key = 0u;
  n.prim_list = -1;
  n.kind = OCT_NODE_INVALID;
  n.level = 0;
  return n;
}

OctNode record(const OctreeNode& c, std::int32_t column) {
  OctNode n;
  n.box = float4{c.centre.x, c.centre.y, c.centre.z, c.half};
  n.key = c.key;
  n.prim_list = c.kind == OCT_NODE_LEAF ? column : -1;
  n.kind = c.kind;
  n.level = c.level;
  return n;
}

// Matrix columns in canonical order. The canonical order is breadth first with children in octant
// order, which is also ascending linear index, so in the linear layout leaves get consecutive
// columns in array order exactly as in the thesis's Figure 12.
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
  out.leaf_rows = leaf_rows_of(tree);
  out.leaf_count = static_cast<std::uint32_t>(tree.leaves);
  out.leaf_prims.assign(static_cast<std::size_t>(out.leaf_rows) * out.leaf_count, -1);
  for (std::size_t i = 0; i < tree.nodes.size(); ++i) {
    const OctreeNode& n = tree.nodes[i];
    if (n.kind != OCT_NODE_LEAF) continue;
    for (std::uint32_t r = 0; r < n.prim_count; ++r)
      out.leaf_prims[static_cast<std::size_t>(r) * out.leaf_count +
                     static_cast<std::size_t>(cols[i])] =
          static_cast<std::int32_t>(tree.leaf_prims[n.first_prim + r]);
  }
}

void fill_stats(const CanonicalOctree& tree, PackedLayout& out) {
  LayoutStats& s = out.stats;
  s.nodes = out.nodes.size();
  s.used_nodes = tree.nodes.size();
  s.leaves = tree.leaves;
  s.empty_leaves = tree.empty_leaves;
  s.internal = tree.internal;
  s.leaf_refs = tree.leaf_prims.size();
  s.matrix_entries = static_cast<std::uint64_t>(out.leaf_rows) * out.leaf_count;
  s.bytes = s.nodes * kNodeBytes + s.matrix_entries * kMatrixEntryBytes;
  s.depth = tree.depth;
}

void pack_linear(const CanonicalOctree& tree, const LayoutLimits& limits, PackedLayout& out) {
  const std::uint32_t rows = leaf_rows_of(tree);
  const std::uint64_t bytes = linear_layout_bytes(tree.depth, tree.leaves, rows);
  const std::uint64_t count = linear_node_count(tree.depth);
  // The kernel indexes the array with 32-bit node indices, and the full array grows as 8^depth:
  // check before allocating, so that an impossible request is a message, not an out-of-memory.
  if (bytes > limits.max_bytes || count > std::numeric_limits<std::uint32_t>::max())
    throw Error(fmt::format(
        "the linear layout for an octree of depth {} needs {:.1f} MiB ({} node slots for the full "
        "tree plus a {} x {} leaf matrix), over the limit of {:.1f} MiB; use a smaller --max-depth "
        "or --layout hash",
        tree.depth, mib(bytes), count, rows, tree.leaves, mib(limits.max_bytes)));
  out.nodes.assign(static_cast<std::size_t>(count), invalid_node());
  const std::vector<std::int32_t> cols = leaf_columns(tree);
  // Walk the canonical tree carrying each node's linear index, derived from its parent's by the
  // kernel's rule; canonical order has parents first, so one forward pass suffices.
  std::vector<std::uint32_t> index(tree.nodes.size(), 0u);
  for (std::size_t i = 0; i < tree.nodes.size(); ++i) {
    const OctreeNode& n = tree.nodes[i];
    out.nodes[index[i]] = record(n, cols[i]);
    if (n.kind != OCT_NODE_INTERNAL) continue;
    for (std::uint32_t o = 0; o < 8u; ++o)
      index[static_cast<std::size_t>(n.children[o])] = linear_child_index(index[i], o);
  }
  fill_matrix(tree, cols, out);
}

void pack_hash(const CanonicalOctree& tree, const LayoutLimits& limits, PackedLayout& out) {
  if (limits.hash_bucket == 0) throw Error("the hash layout needs at least one entry per bucket");
  const std::uint64_t bucket = limits.hash_bucket;
  const std::uint64_t used = tree.nodes.size();
  const std::uint32_t rows = leaf_rows_of(tree);
  const std::uint64_t matrix_bytes = sat_mul(sat_mul(rows, tree.leaves), kMatrixEntryBytes);
  // Start from a load of about 0.77 nodes per bucket entry and grow the table by 5% until no
  // bucket overflows. Each try only counts the keys per slot; the records are placed once, in the
  // table that fits. Morton keys are far from random (siblings are consecutive, so they land in
  // consecutive slots), so whether a size fits is found by trying, not predicted, and it is not
  // monotonic in the size: small steps from below find a table near the smallest that works
  // (coarse steps followed by a refinement gave tables up to twice as large on the test models).
  std::vector<std::uint32_t> fill;
  auto fits = [&](std::uint64_t slots) {
    const std::uint64_t entries = sat_mul(slots, bucket);
    const std::uint64_t bytes = sat_add(sat_mul(entries, kNodeBytes), matrix_bytes);
    if (bytes > limits.max_bytes || entries > std::numeric_limits<std::uint32_t>::max())
      throw Error(fmt::format(
          "the hash layout for {} octree nodes needs {:.1f} MiB ({} slots x {} entries plus a {} x "
          "{} leaf matrix), over the limit of {:.1f} MiB; use a smaller --max-depth or a larger "
          "--max-prims-per-leaf",
          used, mib(bytes), slots, bucket, rows, tree.leaves, mib(limits.max_bytes)));
    fill.assign(static_cast<std::size_t>(slots), 0u);
    for (const OctreeNode& n : tree.nodes)
      if (++fill[hash_slot(n.key, static_cast<std::uint32_t>(slots))] > bucket) return false;
    return true;
  };
  std::uint64_t slots =
      next_prime(std::max<std::uint64_t>(2, (used * 13 + bucket * 10 - 1) / (bucket * 10)));
  while (!fits(slots)) slots = next_prime(slots + slots / 20 + 1);
  const std::vector<std::int32_t> cols = leaf_columns(tree);
  out.nodes.assign(static_cast<std::size_t>(slots * bucket), invalid_node());
  fill.assign(static_cast<std::size_t>(slots), 0u);
  for (std::size_t i = 0; i < tree.nodes.size(); ++i) {
    const std::uint32_t s = hash_slot(tree.nodes[i].key, static_cast<std::uint32_t>(slots));
    // Buckets fill from the front: hash_find stops at the first INVALID entry.
    out.nodes[static_cast<std::size_t>(s * bucket + fill[s]++)] = record(tree.nodes[i], cols[i]);
  }
  out.hash_slots = static_cast<std::uint32_t>(slots);
  out.hash_bucket = static_cast<std::uint32_t>(bucket);
  fill_matrix(tree, cols, out);
}

}  // namespace

const char* layout_name(Layout l) {
  switch (l) {
    case Layout::Exhaustive:
      return "exhaustive";
    case Layout::Linear:
      return "linear";
    case Layout::Hash:
      return "hash";
  }
  return "unknown";
}

const char* traversal_name(Traversal t) {
  switch (t) {
    case Traversal::Bfs:
      return "bfs";
  }
  return "unknown";
}

Layout parse_layout(const std::string& s) {
  for (Layout l : all_layouts())
    if (s == layout_name(l)) return l;
  throw OptionError("--layout",
                    fmt::format("unknown layout '{}': expected exhaustive, linear or hash", s));
}

Traversal parse_traversal(const std::string& s) {
  if (s == traversal_name(Traversal::Bfs)) return Traversal::Bfs;
  throw OptionError("--traversal", fmt::format("unknown traversal '{}': expected bfs", s));
}

std::vector<Layout> all_layouts() { return {Layout::Exhaustive, Layout::Linear, Layout::Hash}; }

std::uint64_t linear_node_count(int depth) {
  if (depth < 0) return 0;
  const std::uint64_t p = pow8(depth + 1);
  return p == kSaturated ? kSaturated : (p - 1) / 7;
}

std::uint64_t linear_layout_bytes(int depth, std::uint64_t leaves, std::uint32_t leaf_rows) {
  return sat_add(sat_mul(linear_node_count(depth), kNodeBytes),
                 sat_mul(sat_mul(leaves, leaf_rows), kMatrixEntryBytes));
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
  out.max_depth = tree.depth;
  switch (layout) {
    case Layout::Exhaustive:
      // No structure: the kernel tests every primitive. Only the root cube is passed on.
      out.max_depth = 0;
      return out;
    case Layout::Linear:
      pack_linear(tree, limits, out);
      break;
    case Layout::Hash:
      pack_hash(tree, limits, out);
      break;
    default:
      throw Error(fmt::format("unknown layout {}", static_cast<std::uint32_t>(layout)));
  }
  fill_stats(tree, out);
  return out;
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
