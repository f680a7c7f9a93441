// What the per-layout conversions (linear_layout.cpp, hash_layout.cpp, sparse_layout.cpp) share:
// saturating size arithmetic, the thesis's record filled from a canonical node, the leaf primitive
// matrix and the statistics. Private to core/src/layouts.
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include "octrace/octree.h"
#include "octrace/octree_layout.h"

namespace octrace {
struct Levels;
}

namespace octrace::layout_detail {

constexpr std::uint64_t kNodeBytes = 32;  // sizeof of either thesis record, asserted below
static_assert(sizeof(OctLinearNode) == kNodeBytes && sizeof(OctHashNode) == kNodeBytes);
constexpr std::uint64_t kMatrixEntryBytes = sizeof(std::int32_t);
constexpr std::uint64_t kSaturated = std::numeric_limits<std::uint64_t>::max();

std::uint64_t pow8(int e);
std::uint64_t sat_add(std::uint64_t a, std::uint64_t b);
std::uint64_t sat_mul(std::uint64_t a, std::uint64_t b);
double mib(std::uint64_t bytes);

// The thesis's node record (section 3.3.3), which the linear and hash layouts both store.
template <class Record>
Record invalid_record() {
  Record n;
  n.box = float4{0.0f, 0.0f, 0.0f, 0.0f};
  n.key = 0u;
  n.leaf = -1;
  n.kind = OCT_NODE_INVALID;
  n.level = 0;
  return n;
}

template <class Record>
Record record_of(const OctreeNode& c, std::int32_t column) {
  Record n;
  n.box = float4{c.centre.x, c.centre.y, c.centre.z, c.half};
  n.key = c.key;
  n.leaf = c.kind == OCT_NODE_LEAF ? column : -1;
  n.kind = c.kind;
  n.level = c.level;
  return n;
}

// Matrix columns in canonical order (breadth first, children in octant order, which is also
// ascending linear index), so in the linear layout leaves get consecutive columns in array order
// exactly as in the thesis's Figure 12. -1 for nodes that are not leaves.
std::vector<std::int32_t> leaf_columns(const CanonicalOctree& tree);
std::uint32_t leaf_rows_of(const CanonicalOctree& tree);
// Fills out.leaf_matrix and out.matrix_params from the tree and the columns.
void fill_matrix(const CanonicalOctree& tree, const std::vector<std::int32_t>& cols,
                 PackedLayout& out);
// out.stats, with `records` the length of the layout's node buffer.
void fill_stats(const CanonicalOctree& tree, std::uint64_t records, PackedLayout& out);

void pack_linear(const CanonicalOctree& tree, const LayoutLimits& limits, PackedLayout& out);
void pack_hash(const CanonicalOctree& tree, const LayoutLimits& limits, PackedLayout& out);
void pack_sparse(const CanonicalOctree& tree, const LayoutLimits& limits, PackedLayout& out);
// The same bytes from the builder's levels (octree_levels.h), for build_sparse_layout.
void pack_sparse_levels(const Levels& levels, const LayoutLimits& limits, PackedLayout& out);

}  // namespace octrace::layout_detail
