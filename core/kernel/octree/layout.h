/* The layout interface every traversal is written against, and the one place that asks which
 * layout the scene uses (OCT_LAYOUT_IS, a compile-time constant in a variant with a fixed layout):
 *   layout_is_flat   the exhaustive layout: no tree, every primitive is tested
 *   layout_root      the root node
 *   layout_child     the child of a node in an octant (bit 0 x, bit 1 y, bit 2 z: set means the
 *                    upper half)
 *   layout_child_mask the octants of an internal node that may hold a child (bit o for octant
 *                    o): the sparse node's child mask, all eight for layouts that store none
 *   layout_node      a node again from the handle a queue kept (not the sparse layout, whose
 *                    nodes store no cube: an INVALID node there)
 *   layout_leaf_prim the i-th primitive slot (base/buffer_list.h) of a leaf's list, -1 past its end
 *   layout_content_box the box inside a node's cube that holds what the node holds (the sparse
 *                    layout's content boxes, where the scene uses them), or 0
 * The node's box travels in OctNodeRef.box. A new layout adds one arm to each function. */
#ifndef OCT_KERNEL_OCTREE_LAYOUT_H
#define OCT_KERNEL_OCTREE_LAYOUT_H

#include "kernel/base/kernel_globals.h"
#include "kernel/base/variant.h"
#include "kernel/octree/hash/access.h"
#include "kernel/octree/linear/access.h"
#include "kernel/octree/node_ref.h"
#include "kernel/octree/sparse/access.h"

oct_device_inline int layout_is_flat(oct_private const OctKernelGlobals* kg) {
  (void)kg; /* unused where the variant fixes the layout */
  return OCT_LAYOUT_IS(kg, OCT_LAYOUT_EXHAUSTIVE);
}

/* 1 and the root in *out, or 0 when the layout holds no node. */
oct_device_inline int layout_root(oct_private const OctKernelGlobals* kg,
                                  oct_private OctNodeRef* out) {
  if (OCT_LAYOUT_IS(kg, OCT_LAYOUT_SPARSE)) return sparse_root(kg, out);
  if (OCT_LAYOUT_IS(kg, OCT_LAYOUT_HASH)) return hash_root(kg, out);
  return linear_root(kg, out);
}

/* 1 and the child in *out, or 0 when the layout has no node there. */
oct_device_inline int layout_child(oct_private const OctKernelGlobals* kg,
                                   oct_private const OctNodeRef* node, uint32_t octant,
                                   oct_private OctNodeRef* out) {
  if (OCT_LAYOUT_IS(kg, OCT_LAYOUT_SPARSE)) return sparse_child(kg, node, octant, out);
  if (OCT_LAYOUT_IS(kg, OCT_LAYOUT_HASH)) return hash_child(kg, node, octant, out);
  return linear_child(kg, node, octant, out);
}

oct_device_inline uint32_t layout_child_mask(oct_private const OctKernelGlobals* kg,
                                             oct_private const OctNodeRef* node) {
  (void)kg; /* unused where the variant fixes the layout */
  if (OCT_LAYOUT_IS(kg, OCT_LAYOUT_SPARSE)) return node->key & 0xffu;
  return 0xffu;
}

oct_device_inline void layout_node(oct_private const OctKernelGlobals* kg, int handle,
                                   oct_private OctNodeRef* out) {
  if (OCT_LAYOUT_IS(kg, OCT_LAYOUT_SPARSE)) {
    sparse_node(kg, handle, out);
  } else if (OCT_LAYOUT_IS(kg, OCT_LAYOUT_HASH)) {
    hash_node(kg, handle, out);
  } else {
    linear_node(kg, handle, out);
  }
}

oct_device_inline int layout_leaf_prim(oct_private const OctKernelGlobals* kg,
                                       oct_private const OctNodeRef* leaf, uint32_t i) {
  if (OCT_LAYOUT_IS(kg, OCT_LAYOUT_SPARSE)) return sparse_leaf_prim(kg, leaf, i);
  if (OCT_LAYOUT_IS(kg, OCT_LAYOUT_HASH)) return hash_leaf_prim(kg, leaf, i);
  return linear_leaf_prim(kg, leaf, i);
}

/* 1 and the content box's corners in lo, hi (node frame), or 0 when the layout stores none. */
oct_device_inline int layout_content_box(oct_private const OctKernelGlobals* kg,
                                         oct_private const OctNodeRef* node, oct_private float* lo,
                                         oct_private float* hi) {
  if (OCT_LAYOUT_IS(kg, OCT_LAYOUT_SPARSE) &&
      (kg->info.sparse.flags & OCT_SPARSE_CONTENT_BOXES) != 0u) {
    sparse_content_box(kg, node, lo, hi);
    return 1;
  }
  (void)node;
  (void)lo;
  (void)hi;
  return 0;
}

#endif
