// The sparse layout (core/kernel/octree/sparse/format.h) from the canonical octree: every node
// that holds primitives, in canonical (breadth-first) order, so that the stored children of a node
// stay contiguous and in octant order; empty leaves are dropped and their parents' child masks say
// so. Leaf lists are copied into one compact array. Refused before allocation when it would not
// fit.
#include <fmt/format.h>

#include <algorithm>
#include <limits>

#include "../parallel_fill.h"
#include "layout_internal.h"
#include "octrace/error.h"
#include "octrace/host_kernel.h"

namespace octrace::layout_detail {

namespace {

constexpr std::uint64_t kSparseNodeBytes = sizeof(OctSparseNode);
constexpr std::uint64_t kSparseRefBytes = sizeof(std::int32_t);
static_assert(kSparseNodeBytes == 8);

// The root is always stored, even as an empty leaf, so that a tree always has one node.
bool stored(const CanonicalOctree& tree, std::size_t i) {
  return i == 0 || tree.nodes[i].kind != OCT_NODE_EMPTY_LEAF;
}

}  // namespace

void pack_sparse(const CanonicalOctree& tree, const LayoutLimits& limits, PackedLayout& out) {
  // Every buffer here is written in full right after it is allocated (parallel_fill.h), in
  // blocks of nodes: each block counts its stored nodes, the counts are summed in order, and each
  // block then numbers its own from its sum on.
  const std::size_t nodes = tree.nodes.size();
  constexpr std::size_t kBlock = 4 * kFillGrain;
  const std::size_t blocks = (nodes + kBlock - 1) / kBlock;
  std::vector<std::uint64_t> block_first(blocks + 1, 0);
  for_blocks(blocks, [&](std::size_t b) {
    std::uint64_t c = 0;
    for (std::size_t i = b * kBlock, end = std::min(nodes, (b + 1) * kBlock); i < end; ++i)
      c += stored(tree, i);
    block_first[b + 1] = c;
  });
  for (std::size_t b = 0; b < blocks; ++b) block_first[b + 1] += block_first[b];
  const std::uint64_t count = block_first[blocks];
  std::vector<std::uint32_t> index = sized_for_filling<std::uint32_t>(nodes);
  for_blocks(blocks, [&](std::size_t b) {
    std::uint64_t c = block_first[b];
    for (std::size_t i = b * kBlock, end = std::min(nodes, (b + 1) * kBlock); i < end; ++i)
      index[i] = stored(tree, i) ? static_cast<std::uint32_t>(c++) : 0u;
  });
  const std::uint64_t refs = tree.leaf_prims.size();
  const std::uint64_t bytes = sparse_layout_bytes(count, refs);
  // Node indices are 32-bit and primitive offsets are signed 32-bit in the kernel.
  if (bytes > limits.max_bytes || count > std::numeric_limits<std::uint32_t>::max() ||
      refs > static_cast<std::uint64_t>(std::numeric_limits<std::int32_t>::max()))
    throw Error(fmt::format(
        "the sparse layout for {} octree nodes needs {:.1f} MiB ({} nodes x {} bytes plus {} leaf "
        "references x {} bytes), over the limit of {:.1f} MiB; use a smaller --max-depth or a "
        "larger --max-prims-per-leaf",
        tree.nodes.size(), mib(bytes), count, kSparseNodeBytes, refs, kSparseRefBytes,
        mib(limits.max_bytes)));
  out.sparse_prims = sized_for_filling<std::int32_t>(static_cast<std::size_t>(refs));
  for_blocks(tree.leaf_prims.size(), [&](std::size_t r) {
    out.sparse_prims[r] = static_cast<std::int32_t>(tree.leaf_prims[r]);
  });
  out.sparse_nodes = sized_for_filling<OctSparseNode>(static_cast<std::size_t>(count));
  for_blocks(nodes, [&](std::size_t i) {
    if (!stored(tree, i)) return;
    const OctreeNode& n = tree.nodes[i];
    OctSparseNode& s = out.sparse_nodes[index[i]];
    if (n.kind == OCT_NODE_INTERNAL) {
      std::uint32_t mask = 0;
      s.first = 0;
      for (std::uint32_t o = 0; o < 8u; ++o) {
        const auto c = static_cast<std::size_t>(n.children[o]);
        if (!stored(tree, c)) continue;
        if (mask == 0) s.first = index[c];
        mask |= 1u << o;
      }
      s.meta = mask;
    } else {
      s.meta = OCT_SPARSE_LEAF_BIT | (n.kind == OCT_NODE_LEAF ? n.prim_count : 0u);
      s.first = n.kind == OCT_NODE_LEAF ? n.first_prim : 0u;
    }
  });
  out.sparse_params.node_count = static_cast<std::uint32_t>(count);
  out.sparse_params.prim_refs = static_cast<std::uint32_t>(refs);
  LayoutStats& st = out.stats;
  st.nodes = count;
  st.used_nodes = count;
  st.leaves = tree.leaves;
  st.empty_leaves = tree.empty_leaves;  // in the tree; not stored
  st.internal = tree.internal;
  st.leaf_refs = refs;
  st.matrix_entries = 0;
  st.bytes = bytes;
  st.depth = tree.depth;
}

}  // namespace octrace::layout_detail
