/* Sparse layout accessors (octree/sparse/format.h). In the OctNodeRef of a sparse node, `leaf`
 * holds the record's `first` (first stored child, or first primitive) and `key` its meta word
 * without the leaf bit (the child mask, or the primitive count); the cube is derived from the
 * parent's, so a node cannot be re-read from its handle alone (sparse_node). */
#ifndef OCT_KERNEL_OCTREE_SPARSE_ACCESS_H
#define OCT_KERNEL_OCTREE_SPARSE_ACCESS_H

#include "kernel/base/kernel_globals.h"
#include "kernel/octree/node_ref.h"

oct_device_inline void sparse_ref_from(OctSparseNode n, int index, float4 box,
                                       oct_private OctNodeRef* out) {
  out->box = box;
  out->handle = index;
  out->leaf = (int32_t)n.first;
  out->key = n.meta & ~OCT_SPARSE_LEAF_BIT;
  if ((n.meta & OCT_SPARSE_LEAF_BIT) == 0u) {
    out->kind = OCT_NODE_INTERNAL;
  } else {
    out->kind = out->key == 0u ? OCT_NODE_EMPTY_LEAF : OCT_NODE_LEAF;
  }
}

/* The cube of the child in `octant` (bit 0 x, bit 1 y, bit 2 z: set means the upper half), the
 * builder's octree_child_centre in the same float operations. */
oct_device_inline float4 sparse_child_box(float4 box, uint32_t octant) {
  float q = box.w * 0.5f;
  float4 c;
  c.x = (octant & 1u) ? box.x + q : box.x - q;
  c.y = (octant & 2u) ? box.y + q : box.y - q;
  c.z = (octant & 4u) ? box.z + q : box.z - q;
  c.w = q;
  return c;
}

/* Axis coordinate of a content-box bound (format.h, OctSparseBounds) of q steps in a cube of
 * centre c and half-size h on that axis: the cube's own faces at 0 and 255, so that a box that
 * reaches a face has the cube's plane there bit for bit. The builder decodes with this function
 * too, to check that the box it stored holds what it must. */
oct_device_inline float sparse_bound_at(float c, float h, uint32_t q) {
  return q == 255u ? c + h : (c - h) + (float)q * (h * (2.0f / 255.0f));
}

/* The content box of a node of the sparse layout: lower and upper corner, in the node's frame
 * (its cube's, octree/cell_ray.h). */
oct_device_inline void sparse_content_box(oct_private const OctKernelGlobals* kg,
                                          oct_private const OctNodeRef* node, oct_private float* lo,
                                          oct_private float* hi) {
  OctSparseBounds b = oct_fetch(kg, sparse_bounds, node->handle);
  lo[0] = sparse_bound_at(node->box.x, node->box.w, b.lo & 0xffu);
  lo[1] = sparse_bound_at(node->box.y, node->box.w, (b.lo >> 8) & 0xffu);
  lo[2] = sparse_bound_at(node->box.z, node->box.w, (b.lo >> 16) & 0xffu);
  hi[0] = sparse_bound_at(node->box.x, node->box.w, b.hi & 0xffu);
  hi[1] = sparse_bound_at(node->box.y, node->box.w, (b.hi >> 8) & 0xffu);
  hi[2] = sparse_bound_at(node->box.z, node->box.w, (b.hi >> 16) & 0xffu);
}

/* 1 and the root in *out, or 0 for an empty array. */
oct_device_inline int sparse_root(oct_private const OctKernelGlobals* kg,
                                  oct_private OctNodeRef* out) {
  if (kg->info.sparse.node_count == 0u) return 0;
  sparse_ref_from(oct_fetch(kg, sparse_nodes, 0), 0, kg->info.root_box, out);
  return 1;
}

/* 1 and the child in *out, or 0 when the parent stores none in that octant (an empty child, or
 * the parent is a leaf). */
oct_device_inline int sparse_child(oct_private const OctKernelGlobals* kg,
                                   oct_private const OctNodeRef* parent, uint32_t octant,
                                   oct_private OctNodeRef* out) {
  if (parent->kind != OCT_NODE_INTERNAL) return 0;
  uint32_t mask = parent->key;
  if (((mask >> octant) & 1u) == 0u) return 0;
  int index = parent->leaf + (int)oct_popcount(mask & ((1u << octant) - 1u));
  sparse_ref_from(oct_fetch(kg, sparse_nodes, index), index, sparse_child_box(parent->box, octant),
                  out);
  return 1;
}

/* A sparse node has no cube of its own to re-read, so a traversal that keeps bare handles (the
 * thesis's BFS queue) cannot use this layout; the host refuses that pairing (core/src/pipeline.cpp)
 * and this arm hands back an INVALID node, which every traversal skips. */
oct_device_inline void sparse_node(oct_private const OctKernelGlobals* kg, int handle,
                                   oct_private OctNodeRef* out) {
  (void)kg;
  out->box = kg->info.root_box;
  out->handle = handle;
  out->kind = OCT_NODE_INVALID;
  out->leaf = -1;
  out->key = 0u;
}

/* The i-th primitive of a leaf, from the reference buffer that `narrow` names (format.h,
 * OctSparseParams.ref_narrow): one load of 4, 2 or 1 bytes. A caller that has tested the scene's
 * ref_narrow once passes the constant 0 for 32-bit references, which leaves the load alone. */
oct_device_inline_always int sparse_leaf_prim_at(oct_private const OctKernelGlobals* kg,
                                                 oct_private const OctNodeRef* leaf, uint32_t i,
                                                 uint32_t narrow) {
  if (i >= leaf->key) return -1;
  int r = leaf->leaf + (int)i;
  if (narrow == 0u) return oct_fetch(kg, sparse_prims, r);
  if (narrow == 1u) return (int)oct_fetch(kg, sparse_prims16, r);
  return (int)oct_fetch(kg, sparse_prims8, r);
}

oct_device_inline int sparse_leaf_prim(oct_private const OctKernelGlobals* kg,
                                       oct_private const OctNodeRef* leaf, uint32_t i) {
  return sparse_leaf_prim_at(kg, leaf, i, kg->info.sparse.ref_narrow);
}

#endif
