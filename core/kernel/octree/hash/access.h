/* Hash layout accessors (octree/hash/format.h): a node is found by scanning the bucket of its
 * Morton key's slot. */
#ifndef OCT_KERNEL_OCTREE_HASH_ACCESS_H
#define OCT_KERNEL_OCTREE_HASH_ACCESS_H

#include "kernel/base/kernel_globals.h"
#include "kernel/octree/leaf_matrix/access.h"
#include "kernel/octree/node_ref.h"

oct_device_inline uint32_t morton_child_key(uint32_t parent_key, uint32_t octant) {
  return (parent_key << 3) | octant;
}

oct_device_inline uint32_t hash_slot(uint32_t key, uint32_t slots) { return key % slots; }

oct_device_inline void hash_ref_from(OctHashNode n, int index, oct_private OctNodeRef* out) {
  out->box = n.box;
  out->handle = index;
  out->kind = n.kind;
  out->leaf = n.leaf;
  out->key = n.key;
}

/* 1 and the node with `key` in *out, or 0 when the tree has no such node. The record the scan
 * matched is the one handed back, so nothing is fetched twice. */
oct_device_inline int hash_find(oct_private const OctKernelGlobals* kg, uint32_t key,
                                oct_private OctNodeRef* out) {
  uint32_t bucket = kg->info.hash.bucket;
  uint32_t base = hash_slot(key, kg->info.hash.slots) * bucket;
  for (uint32_t j = 0u; j < bucket; ++j) {
    OctHashNode n = oct_fetch(kg, hash_nodes, base + j);
    if (n.kind == OCT_NODE_INVALID) return 0; /* buckets fill from the front */
    if (n.key == key) {
      hash_ref_from(n, (int)(base + j), out);
      return 1;
    }
  }
  return 0;
}

oct_device_inline int hash_root(oct_private const OctKernelGlobals* kg,
                                oct_private OctNodeRef* out) {
  return hash_find(kg, 1u, out);
}

oct_device_inline int hash_child(oct_private const OctKernelGlobals* kg,
                                 oct_private const OctNodeRef* parent, uint32_t octant,
                                 oct_private OctNodeRef* out) {
  return hash_find(kg, morton_child_key(parent->key, octant), out);
}

/* The node a queue entry names: its entry index. */
oct_device_inline void hash_node(oct_private const OctKernelGlobals* kg, int handle,
                                 oct_private OctNodeRef* out) {
  hash_ref_from(oct_fetch(kg, hash_nodes, handle), handle, out);
}

oct_device_inline int hash_leaf_prim(oct_private const OctKernelGlobals* kg,
                                     oct_private const OctNodeRef* leaf, uint32_t i) {
  return leaf_matrix_prim(kg, leaf->leaf, i);
}

#endif
