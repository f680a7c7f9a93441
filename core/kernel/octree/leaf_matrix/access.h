/* Reading a leaf's list from the thesis's padded leaf matrix (octree/leaf_matrix/format.h). */
#ifndef OCT_KERNEL_OCTREE_LEAF_MATRIX_ACCESS_H
#define OCT_KERNEL_OCTREE_LEAF_MATRIX_ACCESS_H

#include "kernel/base/kernel_globals.h"

/* The i-th primitive of the leaf in `column`, or -1 past the end of its list. */
oct_device_inline int leaf_matrix_prim(oct_private const OctKernelGlobals* kg, int column,
                                       uint32_t i) {
  if (i >= kg->info.leaf_matrix.rows) return -1;
  return oct_fetch(kg, leaf_matrix, i * kg->info.leaf_matrix.columns + (uint32_t)column);
}

#endif
