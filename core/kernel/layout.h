/* The accessors every traversal is written against: root, node, child(node, octant). Which layout
 * answers is a compile-time constant in a specialised variant (OCT_LAYOUT_FIXED) and a uniform
 * run-time branch on the scene info otherwise. Node handles are indices into the nodes buffer. */
#ifndef OCT_KERNEL_LAYOUT_H
#define OCT_KERNEL_LAYOUT_H

#ifdef OCT_LAYOUT_FIXED
#define OCT_LAYOUT_IS(kg, id) ((OCT_LAYOUT_FIXED) == (id))
#else
#define OCT_LAYOUT_IS(kg, id) ((kg)->info.layout == (uint32_t)(id))
#endif

oct_device_inline OctNode layout_node(oct_private const OctKernelGlobals *kg, int handle) {
  return oct_fetch(kg, nodes, handle);
}

/* Handle of the root, or -1 for an empty buffer; its record goes to *root. */
oct_device_inline int layout_root(oct_private const OctKernelGlobals *kg,
                                  oct_private OctNode *root) {
  if (OCT_LAYOUT_IS(kg, OCT_LAYOUT_HASH)) return hash_find(kg, 1u, root);
  if (kg->info.node_count == 0u) return -1;
  *root = layout_node(kg, 0);
  return 0;
}

/* Handle of the child in `octant` (bit 0 x, bit 1 y, bit 2 z: set means the upper half), or -1;
 * its record goes to *child, fetched once (the hash scan has already read it). */
oct_device_inline int layout_child(oct_private const OctKernelGlobals *kg, int handle,
                                   OctNode node, uint32_t octant, oct_private OctNode *child) {
  if (OCT_LAYOUT_IS(kg, OCT_LAYOUT_HASH)) return hash_child(kg, node, octant, child);
  int idx = linear_child(kg, (uint32_t)handle, octant);
  if (idx >= 0) *child = layout_node(kg, idx);
  return idx;
}

#endif
