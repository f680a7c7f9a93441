/* The thesis's leaf primitive matrix (section 3.3.3, Figure 12), shared by the linear and hash
 * layouts: `rows` rows by `columns` columns (one column per leaf), row-major, padded with -1.
 * Entry (row, column) holds the row-th primitive of the leaf whose record names that column; a
 * column ends at its first -1 or after `rows` entries. Accessors in octree/leaf_matrix/access.h. */
#ifndef OCT_KERNEL_OCTREE_LEAF_MATRIX_FORMAT_H
#define OCT_KERNEL_OCTREE_LEAF_MATRIX_FORMAT_H

/* bytes 0..3 rows (the longest leaf list, at least 1), 4..7 columns (leaves), 8..15 padding.
 * 16 bytes. */
typedef struct OctLeafMatrixParams {
  uint32_t rows;
  uint32_t columns;
  uint32_t pad0;
  uint32_t pad1;
} OctLeafMatrixParams;
OCT_STATIC_ASSERT(sizeof(OctLeafMatrixParams) == 16, oct_leaf_matrix_params_size);

#define OCT_LEAF_MATRIX_BUFFERS(X) X(int32_t, leaf_matrix)

#endif
