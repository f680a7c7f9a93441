/* Linear layout accessors (octree/linear/format.h): the root is slot 0 and the child in `octant`
 * of slot p is slot 8p + octant + 1, when that lies inside the array. */
#ifndef OCT_KERNEL_OCTREE_LINEAR_ACCESS_H
#define OCT_KERNEL_OCTREE_LINEAR_ACCESS_H

#include "kernel/base/kernel_globals.h"
#include "kernel/octree/leaf_matrix/access.h"
#include "kernel/octree/node_ref.h"

/* Index of the child in `octant` of the node at `parent`; the host places nodes with it. */
oct_device_inline uint32_t linear_child_index(uint32_t parent, uint32_t octant) {
  return 8u * parent + octant + 1u;
}

oct_device_inline void linear_node(oct_private const OctKernelGlobals* kg, int index,
                                   oct_private OctNodeRef* out) {
  OctLinearNode n = oct_fetch(kg, linear_nodes, index);
  out->box = n.box;
  out->handle = index;
  out->kind = n.kind;
  out->leaf = n.leaf;
  out->key = n.key;
}

/* 1 and the root in *out, or 0 for an empty array. */
oct_device_inline int linear_root(oct_private const OctKernelGlobals* kg,
                                  oct_private OctNodeRef* out) {
  if (kg->info.linear.node_count == 0u) return 0;
  linear_node(kg, 0, out);
  return 1;
}

/* 1 and the child in *out, or 0 when its slot lies past the array. */
oct_device_inline int linear_child(oct_private const OctKernelGlobals* kg,
                                   oct_private const OctNodeRef* parent, uint32_t octant,
                                   oct_private OctNodeRef* out) {
  uint32_t idx = linear_child_index((uint32_t)parent->handle, octant);
  if (idx >= kg->info.linear.node_count) return 0;
  linear_node(kg, (int)idx, out);
  return 1;
}

oct_device_inline int linear_leaf_prim(oct_private const OctKernelGlobals* kg,
                                       oct_private const OctNodeRef* leaf, uint32_t i) {
  return leaf_matrix_prim(kg, leaf->leaf, i);
}

#endif
