/* The sparse layout's leaf corners (format.h, sparse_corners): eight triangles of a leaf tested for
 * one ray at once. The corners of eight consecutive references are eight consecutive floats of
 * each of the nine rows, so a block is nine eight-wide loads, and the test is the watertight one
 * (geom/triangle.h) in eight-wide loops over the block's triangles. Every (ray, triangle) pair
 * gets the value the one-triangle tests give it, bit for bit: the same corner minus the ray's
 * origin on the ray's axes, the same triangle_edges_sheared and triangle_t. The packet walk
 * (traverse_packet.h, packet_leaf_blocks) and the one-ray leaf test (leaf_test.h) both use it. */
#ifndef OCT_KERNEL_OCTREE_SPARSE_CORNERS_H
#define OCT_KERNEL_OCTREE_SPARSE_CORNERS_H

#include "kernel/base/kernel_globals.h"
#include "kernel/base/lanes8.h"
#include "kernel/geom/hit.h"
#include "kernel/geom/primitive.h"
#include "kernel/geom/triangle.h"
#include "kernel/octree/node_ref.h"
#include "kernel/octree/sparse/access.h"

/* 1 where the one-ray walk tests leaves in blocks (leaf_test.h): the host's compat header sets it,
 * for TBB. OpenCL and CUDA trace with no corners (their uploads leave them out), and the block
 * code compiled into their one-ray walk all the same, never run, made PoCL's walk 40% slower
 * (bunny 15.8 -> 22.2 ms: PoCL vectorizes across work items, and the private arrays of a block
 * stood in its way), so there it is not compiled. */
#ifndef OCT_HAVE_LEAF_BLOCKS
#define OCT_HAVE_LEAF_BLOCKS 0
#endif

/* Eight triangles' corners, permuted to a ray's axes: q[v][a][j] is coordinate k[a] of corner v
 * of the block's triangle j. */
typedef struct OctCornerBlock {
  float q[3][3][OCT_LANES8];
} OctCornerBlock;

/* 1 when the scene stores leaf corners and tests triangles by the watertight test only, which is
 * what the blocks do. */
oct_device_inline int sparse_corners_apply(oct_private const OctKernelGlobals* kg) {
  return OCT_LAYOUT_IS(kg, OCT_LAYOUT_SPARSE) &&
         (kg->info.sparse.flags & OCT_SPARSE_LEAF_CORNERS) != 0u &&
         OCT_HAS_FEATURE(&kg->info, OCT_FEATURE_TRIANGLES) &&
         !OCT_HAS_FEATURE(&kg->info, OCT_ACCURACY_TRI_MT);
}

/* The block of the leaf's references b .. b + 7 on axes kx, ky, kz. Entries past the leaf's end
 * are the next leaf's triangles, or the rows' zeros: callers mask them off (sparse_block_mask). */
oct_device_inline_always void sparse_corner_block(oct_private const OctKernelGlobals* kg,
                                                  oct_private const OctNodeRef* leaf, uint32_t b,
                                                  int kx, int ky, int kz,
                                                  oct_private OctCornerBlock* out) {
  int stride = (int)OCT_SPARSE_CORNER_STRIDE(kg->info.sparse.prim_refs);
  int k[3];
  k[0] = kx;
  k[1] = ky;
  k[2] = kz;
  for (int v = 0; v < 3; ++v)
    for (int a = 0; a < 3; ++a) {
      /* A signed index, which cannot wrap: the eight loads are then one contiguous load (an
       * unsigned one may wrap between them, and was compiled to eight). */
      int row = (3 * v + k[a]) * stride + leaf->leaf + (int)b;
      for (int j = 0; j < OCT_LANES8; ++j) out->q[v][a][j] = oct_fetch(kg, sparse_corners, row + j);
    }
}

/* Bit j set for the block's triangles that belong to the leaf: references b + j below its count. */
oct_device_inline uint32_t sparse_block_mask(oct_private const OctNodeRef* leaf, uint32_t b) {
  uint32_t left = leaf->key - b;
  return left >= 8u ? 0xffu : (1u << left) - 1u;
}

/* The block's triangles of `in_leaf` against one ray (shear sx, sy, sz; origin ox, oy, oz on the
 * ray's axes; range tmin .. tmax): triangle_test8 with the ray in every lane. Returns the
 * triangles hit, with their distances in t[]. */
oct_device_inline_always uint32_t sparse_block_test(oct_private const OctCornerBlock* c, float sx,
                                                    float sy, float sz, float ox, float oy,
                                                    float oz, float tmin, float tmax,
                                                    uint32_t in_leaf, oct_private float* t) {
  float r[3][3][OCT_LANES8];
  float ray[5][OCT_LANES8]; /* sx, sy, sz, tmin, tmax in every lane */
  /* The lane loops innermost (octree/traverse_packet.h says why). */
  for (int v = 0; v < 3; ++v)
    for (int j = 0; j < OCT_LANES8; ++j) {
      r[v][0][j] = c->q[v][0][j] - ox;
      r[v][1][j] = c->q[v][1][j] - oy;
      r[v][2][j] = c->q[v][2][j] - oz;
    }
  for (int j = 0; j < OCT_LANES8; ++j) {
    ray[0][j] = sx;
    ray[1][j] = sy;
    ray[2][j] = sz;
    ray[3][j] = tmin;
    ray[4][j] = tmax;
  }
  return triangle_test8(r, ray[0], ray[1], ray[2], ray[3], ray[4], in_leaf, t);
}

/* Offers the block's hits `hit` (sparse_block_test) to *h, by their primitives' ids. */
oct_device_inline void sparse_block_offer(oct_private const OctKernelGlobals* kg,
                                          oct_private const OctNodeRef* leaf, uint32_t b,
                                          uint32_t hit, oct_private const float* t,
                                          oct_private OctHitState* h) {
  uint32_t narrow = kg->info.sparse.ref_narrow;
  for (int j = 0; j < OCT_LANES8; ++j)
    if ((hit >> j) & 1u)
      hit_offer(h, prim_of_slot(kg, sparse_leaf_prim_at(kg, leaf, b + (uint32_t)j, narrow)), t[j]);
}

#endif
