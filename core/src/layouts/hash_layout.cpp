// The hash layout (thesis section 3.3.2.1) from the canonical octree: node records in buckets of a
// table of m slots, each placed by the kernel's own key and slot rules (Morton keys, hash_slot),
// and the thesis's leaf primitive matrix.
#include <fmt/format.h>

#include <algorithm>
#include <limits>

#include "layout_internal.h"
#include "octrace/error.h"
#include "octrace/host_kernel.h"

namespace octrace::layout_detail {

namespace {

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

}  // namespace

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
  out.hash_nodes.assign(static_cast<std::size_t>(slots * bucket), invalid_record<OctHashNode>());
  fill.assign(static_cast<std::size_t>(slots), 0u);
  for (std::size_t i = 0; i < tree.nodes.size(); ++i) {
    const std::uint32_t s = hash_slot(tree.nodes[i].key, static_cast<std::uint32_t>(slots));
    // Buckets fill from the front: hash_find stops at the first INVALID entry.
    out.hash_nodes[static_cast<std::size_t>(s * bucket + fill[s]++)] =
        record_of<OctHashNode>(tree.nodes[i], cols[i]);
  }
  out.hash_params.slots = static_cast<std::uint32_t>(slots);
  out.hash_params.bucket = static_cast<std::uint32_t>(bucket);
  fill_matrix(tree, cols, out);
  fill_stats(tree, out.hash_nodes.size(), out);
}

}  // namespace octrace::layout_detail
