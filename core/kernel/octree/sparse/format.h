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
 *   sparse_corners the corners of the triangle each leaf reference names, in reference order and
 *                 one row per coordinate: entry (3 v + a) * OCT_SPARSE_CORNER_STRIDE(prim_refs) + r
 *                 is coordinate a (x, y, z) of corner v of reference r's triangle (its
 *                 tri_vertices entry 3 s + v), zeros past the last reference; present where
 *                 OctSparseParams.flags has OCT_SPARSE_LEAF_CORNERS, one unused entry elsewhere.
 *                 It lets a packet test eight triangles of a leaf for one ray with eight-wide
 *                 loads (octree/traverse_packet.h, packet_leaf_blocks).
 *
 * Memory: 16 bytes per existing node (record and content box) plus 1, 2 or 4 bytes per leaf
 * reference (a largest primitive id up to 255, up to 65535, or above); the leaf corners, where
 * built, 36 bytes more per reference (a copy of the triangles' corners, counted apart from the
 * layout's bytes, as tri_vertices is). */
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

/* OctSparseParams.flags. CONTENT_BOXES: sparse_bounds holds every node's content box and the walk
 * tests them (without it the walk ignores sparse_bounds; prepare_scene sets it for scenes with
 * triangles: on the point clouds the test cost more than it culled). LEAF_CORNERS: sparse_corners
 * holds the leaves' triangle corners (prepare_run sets it for scenes of triangles only, whose nine
 * rows have fewer than 2^31 entries, the kernel's signed index; the backends that never trace
 * packets upload the scene without them). */
#define OCT_SPARSE_CONTENT_BOXES 1u
#define OCT_SPARSE_LEAF_CORNERS 2u
#define OCT_SPARSE_FLAGS_ALL 3u

/* Row length of sparse_corners for `refs` references: the references and 8 entries to spare, so
 * that an eight-wide load at any reference stays inside its row, rounded up to a multiple of 8. */
#define OCT_SPARSE_CORNER_STRIDE(refs) ((((uint32_t)(refs)) + 15u) & ~7u)

/* bytes 0..3 node_count (entries of sparse_nodes), 4..7 prim_refs (leaf references),
 * 8..11 flags (OCT_SPARSE_*), 12..15 ref_narrow (where the leaf references are: 0 sparse_prims,
 * 32-bit; 1 sparse_prims16; 2 sparse_prims8). 16 bytes. */
typedef struct OctSparseParams {
  uint32_t node_count;
  uint32_t prim_refs;
  uint32_t flags;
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
  X(uint16_t, sparse_prims16)    \
  X(uint8_t, sparse_prims8)      \
  X(OctSparseBounds, sparse_bounds) X(float, sparse_corners)

#endif
