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

oct_device_inline void leaf_test(oct_private const OctKernelGlobals* kg,
                                 oct_private const OctRayState* ray,
                                 oct_private const OctNodeRef* leaf, oct_private OctHitState* hit,
                                 int any_hit) {
  for (uint32_t i = 0u;; ++i) {
    int id = layout_leaf_prim(kg, leaf, i);
    if (id < 0) break;
    hit->prims_tested += 1u;
    prim_test(kg, ray, id, hit);
    if (any_hit && hit->prim >= 0) return;
  }
}

#endif
