// The linear layout (thesis section 3.3.2.2) from the canonical octree: the full-tree array of
// node records, each placed by the kernel's own index rule (linear_child_index), and the thesis's
// leaf primitive matrix. Refused before allocation when it would not fit.
#include <fmt/format.h>

#include <limits>

#include "layout_internal.h"
#include "octrace/error.h"
#include "octrace/host_kernel.h"

namespace octrace::layout_detail {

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
  out.linear_nodes.assign(static_cast<std::size_t>(count), invalid_record<OctLinearNode>());
  const std::vector<std::int32_t> cols = leaf_columns(tree);
  // Walk the canonical tree carrying each node's linear index, derived from its parent's by the
  // kernel's rule; canonical order has parents first, so one forward pass suffices.
  std::vector<std::uint32_t> index(tree.nodes.size(), 0u);
  for (std::size_t i = 0; i < tree.nodes.size(); ++i) {
    const OctreeNode& n = tree.nodes[i];
    out.linear_nodes[index[i]] = record_of<OctLinearNode>(n, cols[i]);
    if (n.kind != OCT_NODE_INTERNAL) continue;
    for (std::uint32_t o = 0; o < 8u; ++o)
      index[static_cast<std::size_t>(n.children[o])] = linear_child_index(index[i], o);
  }
  out.linear_params.node_count = static_cast<std::uint32_t>(count);
  fill_matrix(tree, cols, out);
  fill_stats(tree, out.linear_nodes.size(), out);
}

}  // namespace octrace::layout_detail
