/* Hash layout (thesis section 3.3.2.1): node keys are Morton codes, root key 1, child key
 * (parent << 3) | octant; a key lives in slot key mod m, and each slot is a fixed-size bucket of
 * hash_bucket entries scanned until the key matches (open chaining in a sequential list).
 *
 *   key bits: [1][3 bits level 1 octant][3 bits level 2 octant]...  32-bit keys allow depth 10.
 *   nodes buffer: m slots * hash_bucket entries, entry (slot, j) at slot * hash_bucket + j. */
#ifndef OCT_KERNEL_LAYOUT_HASH_H
#define OCT_KERNEL_LAYOUT_HASH_H

#define OCT_MORTON_MAX_DEPTH 10

oct_device_inline uint32_t morton_child_key(uint32_t parent_key, uint32_t octant) {
  return (parent_key << 3) | octant;
}

oct_device_inline uint32_t hash_slot(uint32_t key, uint32_t slots) { return key % slots; }

/* Index in the nodes buffer of the node with `key`, or -1 when the tree has no such node; the
 * record the scan matched is handed back in *found so that callers need not fetch it again. */
oct_device_inline int hash_find(oct_private const OctKernelGlobals *kg, uint32_t key,
                                oct_private OctNode *found) {
  uint32_t base = hash_slot(key, kg->info.hash_slots) * kg->info.hash_bucket;
  for (uint32_t j = 0u; j < kg->info.hash_bucket; ++j) {
    OctNode n = oct_fetch(kg, nodes, base + j);
    if (n.kind == OCT_NODE_INVALID) return -1; /* buckets fill from the front */
    if (n.key == key) {
      *found = n;
      return (int)(base + j);
    }
  }
  return -1;
}

oct_device_inline int hash_child(oct_private const OctKernelGlobals *kg, OctNode parent,
                                 uint32_t octant, oct_private OctNode *child) {
  return hash_find(kg, morton_child_key(parent.key, octant), child);
}

#endif
