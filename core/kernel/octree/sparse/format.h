/* Sparse layout, host-visible part: octrace's compact octree, after Laine and Karras ("Efficient
 * Sparse Voxel Octrees", 2010). Only nodes that exist are stored: the children of an internal node
 * that hold primitives are stored together, in octant order, and the node keeps a child mask and
 * the index of its first stored child; empty children are not stored at all. Leaves are ranges of
 * one compact primitive-index array, with no -1 padding. No node stores its cube: the traversal
 * derives each child's cube from its parent's (centre +- half / 2 per octant bit, exact on the
 * builder's dyadic grid, core/src/octree_cells.cpp), starting from OctSceneInfo.root_box (relative
 * to OctSceneInfo.root_origin, like every cube: octree/cell_ray.h).
 * Accessors in octree/sparse/access.h.
 *
 *   sparse_nodes  node 0 is the root; the stored children of a node are contiguous
 *   sparse_prims  every leaf's primitive ids, leaf after leaf, ascending within a leaf, as 32-bit
 *                 references; or, when the largest id fits, the same in sparse_prims16 (16-bit)
 *                 or sparse_prims8 (8-bit), and the other two buffers hold one unused entry
 *                 (OctSparseParams.ref_narrow says which buffer)
 *   sparse_bounds each node's content box (OctSparseBounds), at the node's index
 *
 * Memory: 16 bytes per existing node (record and content box) plus 1, 2 or 4 bytes per leaf
 * reference (a largest primitive id up to 255, up to 65535, or above). */
#ifndef OCT_KERNEL_OCTREE_SPARSE_FORMAT_H
#define OCT_KERNEL_OCTREE_SPARSE_FORMAT_H

/* Set in OctSparseNode.meta for a leaf. */
#define OCT_SPARSE_LEAF_BIT 0x80000000u

/* One existing node.
 *   bytes 0..3 meta   internal: bits 0..7 the child mask (bit o set: the child in octant o is
 *                     stored), other bits 0. Leaf: OCT_SPARSE_LEAF_BIT | primitive count (a count
 *                     of 0 is an empty leaf, which only the root of an empty tree can be).
 *   bytes 4..7 first  internal: index in sparse_nodes of the first stored child. Leaf: index in
 *                     sparse_prims of the first primitive.
 * 8 bytes. */
typedef struct OctSparseNode {
  uint32_t meta;
  uint32_t first;
} OctSparseNode;
OCT_STATIC_ASSERT(sizeof(OctSparseNode) == 8, oct_sparse_node_size);

/* bytes 0..3 node_count (entries of sparse_nodes), 4..7 prim_refs (leaf references),
 * 8..11 content_boxes (1: sparse_bounds holds every node's content box and the walk tests them;
 * 0: the walk ignores sparse_bounds; prepare_scene sets 1 for scenes with triangles: on the point
 * clouds the test cost more than it culled), 12..15 ref_narrow (where the leaf references are:
 * 0 sparse_prims, 32-bit; 1 sparse_prims16; 2 sparse_prims8). 16 bytes. */
typedef struct OctSparseParams {
  uint32_t node_count;
  uint32_t prim_refs;
  uint32_t content_boxes;
  uint32_t ref_narrow;
} OctSparseParams;
OCT_STATIC_ASSERT(sizeof(OctSparseParams) == 16, oct_sparse_params_size);

/* What a stored node holds, as a box inside its cube: the bounds of its primitives (a leaf) or of
 * its children's boxes (an internal node), clipped to the cube, in steps of 2 half / 255 from the
 * cube's lower corner, rounded outward with a step to spare (core/src/layouts/sparse_bounds.cpp).
 * The traversal enters a child only where the ray meets this box, which is what a bounding volume
 * hierarchy gets from its tight boxes: most cells a ray crosses near a surface hold none of it
 * where the ray passes. Decoded by sparse_bound_at (access.h).
 *   bytes 0..3 lo  bits 0..7 x, 8..15 y, 16..23 z: steps from the lower corner
 *   bytes 4..7 hi  the same for the upper bound; 255 is the cube's upper face
 * 8 bytes, in sparse_bounds at the node's index. */
typedef struct OctSparseBounds {
  uint32_t lo;
  uint32_t hi;
} OctSparseBounds;
OCT_STATIC_ASSERT(sizeof(OctSparseBounds) == 8, oct_sparse_bounds_size);

#define OCT_SPARSE_BUFFERS(X)    \
  X(OctSparseNode, sparse_nodes) \
  X(int32_t, sparse_prims)       \
  X(uint16_t, sparse_prims16) X(uint8_t, sparse_prims8) X(OctSparseBounds, sparse_bounds)

#endif
