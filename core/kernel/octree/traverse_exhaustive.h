/* Exhaustive tracing: every primitive against every ray (the thesis's baseline); with any_hit, up
 * to the first primitive hit in the ray's range. */
#ifndef OCT_KERNEL_OCTREE_TRAVERSE_EXHAUSTIVE_H
#define OCT_KERNEL_OCTREE_TRAVERSE_EXHAUSTIVE_H

#include "kernel/base/kernel_globals.h"
#include "kernel/geom/hit.h"
#include "kernel/geom/primitive.h"
#include "kernel/geom/ray.h"

oct_device_inline void traverse_exhaustive(oct_private const OctKernelGlobals* kg,
                                           oct_private const OctRayState* ray,
                                           oct_private OctHitState* hit, int any_hit) {
  for (uint32_t i = 0u; i < kg->info.prim_count; ++i) {
    hit->prims_tested += 1u;
    prim_test(kg, ray, (int)i, hit);
    if (any_hit && hit->prim >= 0) return;
  }
}

#endif
