/* Linear layout (thesis section 3.3.2.2): root at index 0, children of node p at 8p + 1 .. 8p + 8,
 * the array sized for the full tree of the chosen depth; absent nodes are INVALID entries. */
#ifndef OCT_KERNEL_LAYOUT_LINEAR_H
#define OCT_KERNEL_LAYOUT_LINEAR_H

oct_device_inline uint32_t linear_child_index(uint32_t parent, uint32_t octant) {
  return 8u * parent + octant + 1u;
}

/* Index of the child or -1 when it lies past the array. */
oct_device_inline int linear_child(oct_private const OctKernelGlobals *kg, uint32_t parent,
                                   uint32_t octant) {
  uint32_t idx = linear_child_index(parent, octant);
  return idx < kg->info.node_count ? (int)idx : -1;
}

#endif
