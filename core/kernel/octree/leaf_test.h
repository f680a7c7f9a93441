/* Testing the primitives of a leaf against the ray, through the layout's leaf list. With any_hit
 * (an occlusion query) the test stops at the first primitive hit in the ray's range. */
#ifndef OCT_KERNEL_OCTREE_LEAF_TEST_H
#define OCT_KERNEL_OCTREE_LEAF_TEST_H

#include "kernel/base/kernel_globals.h"
#include "kernel/geom/hit.h"
#include "kernel/geom/primitive.h"
#include "kernel/geom/ray.h"
#include "kernel/octree/layout.h"
#include "kernel/octree/node_ref.h"
#include "kernel/octree/sparse/corners.h"

/* leaf_test with the sparse layout's reference width (octree/sparse/format.h) as a parameter,
 * so that the loop over 32-bit references, the only kind the other layouts have, is compiled
 * with the constant 0 and tests no width per reference. Measured on TBB ray by ray (bunny, 2
 * threads): one loop testing the width per reference took 4.5% longer, this split does not. */
oct_device_inline_always void leaf_test_refs(oct_private const OctKernelGlobals* kg,
                                             oct_private const OctRayState* ray,
                                             oct_private const OctNodeRef* leaf,
                                             oct_private OctHitState* hit, int any_hit,
                                             uint32_t narrow) {
  for (uint32_t i = 0u;; ++i) {
    int id = OCT_LAYOUT_IS(kg, OCT_LAYOUT_SPARSE) ? sparse_leaf_prim_at(kg, leaf, i, narrow)
                                                  : layout_leaf_prim(kg, leaf, i);
    if (id < 0) break;
    hit->prims_tested += 1u;
    prim_test(kg, ray, id, hit);
    if (any_hit && hit->prim >= 0) return;
  }
}

/* Leaves of fewer triangles than this are tested one triangle at a time even where the scene
 * stores leaf corners: a block tests eight whatever the leaf holds. */
#define OCT_LEAF_BLOCKS_MIN 3u

/* The leaf's triangles from the scene's leaf corners (octree/sparse/corners.h), eight at a time:
 * the hits and the count of leaf_test_refs, whose one-triangle tests give each triangle the same
 * value, bit for bit. For a closest-hit query only: an occlusion query stops at its first hit in
 * the leaf's order, which a block does not know. */
#if OCT_HAVE_LEAF_BLOCKS
oct_device_inline void leaf_test_blocks(oct_private const OctKernelGlobals* kg,
                                        oct_private const OctRayState* ray,
                                        oct_private const OctNodeRef* leaf,
                                        oct_private OctHitState* hit) {
  float ox = vec3_get(ray->org, ray->kx), oy = vec3_get(ray->org, ray->ky),
        oz = vec3_get(ray->org, ray->kz);
  for (uint32_t b = 0u; b < leaf->key; b += 8u) {
    OctCornerBlock c;
    sparse_corner_block(kg, leaf, b, ray->kx, ray->ky, ray->kz, &c);
    float t[OCT_LANES8];
    uint32_t got = sparse_block_test(&c, ray->sx, ray->sy, ray->sz, ox, oy, oz, ray->tmin,
                                     ray->tmax, sparse_block_mask(leaf, b), t);
    if (got != 0u) sparse_block_offer(kg, leaf, b, got, t, hit);
  }
  hit->prims_tested += leaf->key;
}
#endif

oct_device_inline void leaf_test(oct_private const OctKernelGlobals* kg,
                                 oct_private const OctRayState* ray,
                                 oct_private const OctNodeRef* leaf, oct_private OctHitState* hit,
                                 int any_hit) {
#if OCT_HAVE_LEAF_BLOCKS
  if (!any_hit && leaf->key >= OCT_LEAF_BLOCKS_MIN && sparse_corners_apply(kg)) {
    leaf_test_blocks(kg, ray, leaf, hit);
    return;
  }
#endif
  uint32_t narrow = OCT_LAYOUT_IS(kg, OCT_LAYOUT_SPARSE) ? kg->info.sparse.ref_narrow : 0u;
  if (narrow == 0u) {
    leaf_test_refs(kg, ray, leaf, hit, any_hit, 0u);
  } else {
    leaf_test_refs(kg, ray, leaf, hit, any_hit, narrow);
  }
}

#endif
