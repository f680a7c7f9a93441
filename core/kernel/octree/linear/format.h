/* Linear layout, host-visible part (thesis section 3.3.2.2): one array of node records sized for
 * the full tree of the chosen depth, root at index 0, children of node p at 8p + 1 .. 8p + 8;
 * absent nodes are INVALID records. Accessors in octree/linear/access.h. */
#ifndef OCT_KERNEL_OCTREE_LINEAR_FORMAT_H
#define OCT_KERNEL_OCTREE_LINEAR_FORMAT_H

/* One slot of the array: the thesis's node record (section 3.3.3).
 *   bytes  0..15 box        centre x, y, z and half-size (w) of the node's cube
 *   bytes 16..19 key        Morton key (root 1, child (parent << 3) | octant); 0 when INVALID.
 *                           The linear rule does not need it; it is kept so the record is the
 *                           thesis's, and the tests check that the index rule and the key agree.
 *   bytes 20..23 leaf       column of the leaf primitive matrix, -1 unless kind is LEAF
 *   bytes 24..27 kind       OCT_NODE_*
 *   bytes 28..31 level      depth below the root (root 0)
 * 32 bytes. */
typedef struct OctLinearNode {
  float4 box;
  uint32_t key;
  int32_t leaf;
  int32_t kind;
  int32_t level;
} OctLinearNode;
OCT_STATIC_ASSERT(sizeof(OctLinearNode) == 32, oct_linear_node_size);

/* bytes 0..3 node_count (slots in linear_nodes), 4..15 padding. 16 bytes. */
typedef struct OctLinearParams {
  uint32_t node_count;
  uint32_t pad0;
  uint32_t pad1;
  uint32_t pad2;
} OctLinearParams;
OCT_STATIC_ASSERT(sizeof(OctLinearParams) == 16, oct_linear_params_size);

#define OCT_LINEAR_BUFFERS(X) X(OctLinearNode, linear_nodes)

#endif
