// Device layouts converted from the canonical octree: exhaustive (no structure), linear and hash
// (thesis sections 3.3.2 and 3.3.3) and sparse (octrace's compact tree), each packed into its own
// records (core/kernel/octree/<layout>/ format.h) plus the thesis's leaf primitive matrix. One
// conversion per layout, each in its own file under core/src/layouts/.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "octrace/host_buffer.h"
#include "octrace/kernel_types.h"
#include "octrace/octree.h"

namespace octrace {

enum class Layout : std::uint32_t {
  Exhaustive = OCT_LAYOUT_EXHAUSTIVE,
  Linear = OCT_LAYOUT_LINEAR,
  Hash = OCT_LAYOUT_HASH,
  Sparse = OCT_LAYOUT_SPARSE,
};
enum class Traversal : std::uint32_t { Bfs = OCT_TRAVERSAL_BFS, Ordered = OCT_TRAVERSAL_ORDERED };

const char* layout_name(Layout l);
const char* traversal_name(Traversal t);
Layout parse_layout(const std::string& s);        // throws OptionError("--layout")
Traversal parse_traversal(const std::string& s);  // throws OptionError("--traversal")
std::vector<Layout> all_layouts();
std::vector<Traversal> all_traversals();
// False for the one pairing that cannot work: the thesis's BFS re-reads queued nodes from bare
// handles, and sparse nodes store no cube (core/kernel/octree/sparse/access.h). The exhaustive
// layout has no tree and accepts every traversal name.
bool traversal_supports(Layout layout, Traversal traversal);
// Every pairing worth running: each tree layout with each traversal it supports, and the
// exhaustive layout once (with bfs, the name its kernel variants carry).
std::vector<std::pair<Layout, Traversal>> layout_traversal_pairs();

struct LayoutLimits {
  std::uint64_t max_bytes = 2ull << 30;  // refuse a layout bigger than this
  std::uint32_t hash_bucket = 4;         // entries per hash slot
};

struct LayoutStats {
  std::uint64_t nodes = 0;       // records in the layout's node buffer (including INVALID slots)
  std::uint64_t used_nodes = 0;  // records that hold a tree node
  std::uint64_t leaves = 0;
  std::uint64_t empty_leaves = 0;
  std::uint64_t internal = 0;
  std::uint64_t leaf_refs = 0;       // primitive references over all leaves
  std::uint64_t matrix_entries = 0;  // leaf_rows * leaf_count, padding included
  std::uint64_t bytes = 0;           // node buffer plus leaf primitive matrix
  int depth = 0;
};

// The buffers of every layout (OCT_LAYOUT_BUFFERS: linear_nodes, hash_nodes, leaf_matrix) and
// their parameters; a conversion fills only its own layout's, the rest stay empty.
struct PackedLayout {
  Layout layout = Layout::Exhaustive;
#define OCT_X_LAYOUT_VECTOR(type, name) HostBuffer<type> name;
  OCT_LAYOUT_BUFFERS(OCT_X_LAYOUT_VECTOR)
#undef OCT_X_LAYOUT_VECTOR
  OctLinearParams linear_params{};
  OctHashParams hash_params{};
  OctLeafMatrixParams matrix_params{};  // rows x columns of leaf_matrix, row-major, -1 padded
  OctSparseParams sparse_params{};
  float4 root_box{0, 0, 0, 0};     // relative to root_origin (CanonicalOctree::origin)
  float4 root_origin{0, 0, 0, 0};  // xyz: CanonicalOctree::origin
  int max_depth = 0;
  LayoutStats stats;
};

// Entries of a full linear array of this depth: (8^(d+1) - 1) / 7.
std::uint64_t linear_node_count(int depth);
// Bytes of the linear layout for a tree before it is allocated.
std::uint64_t linear_layout_bytes(int depth, std::uint64_t leaves, std::uint32_t leaf_rows);
// OctSparseParams.ref_narrow for a tree whose largest leaf reference is `largest`: 2 (8-bit
// references, sparse_prims8) up to 255, 1 (16-bit, sparse_prims16) up to 65535, 0 (32-bit,
// sparse_prims) above.
std::uint32_t sparse_ref_narrow(std::uint32_t largest);
// Bytes of the sparse layout: 16 per stored node (its record and its content box), and its leaf
// references at the width that holds `largest_ref`.
std::uint64_t sparse_layout_bytes(std::uint64_t nodes, std::uint64_t refs,
                                  std::uint32_t largest_ref);
// Entries of the reference buffer that `narrow` names, in a PackedLayout or a PreparedScene.
template <class Buffers>
std::size_t sparse_ref_capacity(const Buffers& b, std::uint32_t narrow) {
  return narrow == 0 ? b.sparse_prims.size()
                     : (narrow == 1 ? b.sparse_prims16.size() : b.sparse_prims8.size());
}
// Leaf reference r, as the kernel's sparse_leaf_prim reads it; r below sparse_ref_capacity.
template <class Buffers>
std::int32_t sparse_ref_at(const Buffers& b, std::uint32_t narrow, std::uint64_t r) {
  const auto i = static_cast<std::size_t>(r);
  return narrow == 0
             ? b.sparse_prims[i]
             : (narrow == 1 ? std::int32_t{b.sparse_prims16[i]} : std::int32_t{b.sparse_prims8[i]});
}

// The thesis's own accounting (section 3.3.3, Table 1): a full tree of height h has 8^h leaves and
// 8^(h-1) internal nodes in its formula; memory in indices = full tree + leaves * rows.
std::uint64_t thesis_full_tree_nodes(int h);
std::uint64_t thesis_index_memory(std::uint64_t full_tree, std::uint64_t leaves,
                                  std::uint32_t rows);

// Throws Error naming the size (and suggesting a smaller depth or another layout) when the layout
// would exceed limits.max_bytes.
PackedLayout pack_layout(const CanonicalOctree& tree, Layout layout, const LayoutLimits& limits);

// pack_layout(build_octree(scene, params, options), Layout::Sparse, limits), byte for byte, in one
// pass: the sparse layout is written from the builder's levels, without the canonical tree's
// nodes (prepare_run's path for the sparse layout). *build_threads, when given, receives
// CanonicalOctree::build_threads. Throws as build_octree and pack_layout do.
PackedLayout build_sparse_layout(const Scene& scene, const OctreeParams& params,
                                 const LayoutLimits& limits, const OctreeBuildOptions& options = {},
                                 int* build_threads = nullptr);

// True when the BFS ring queue (OCT_BFS_QUEUE_SIZE) cannot overflow for a tree of this depth.
bool bfs_queue_fits(int depth);

}  // namespace octrace
