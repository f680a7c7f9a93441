/* The one place that picks the traversal (OCT_TRAVERSAL_IS, a compile-time constant in a variant
 * with a fixed traversal). The exhaustive layout has no tree, so it has one way to be traced. */
#ifndef OCT_KERNEL_OCTREE_TRAVERSE_H
#define OCT_KERNEL_OCTREE_TRAVERSE_H

#include "kernel/base/kernel_globals.h"
#include "kernel/base/variant.h"
#include "kernel/geom/hit.h"
#include "kernel/geom/ray.h"
#include "kernel/octree/layout.h"
#include "kernel/octree/traverse_bfs.h"
#include "kernel/octree/traverse_exhaustive.h"
#include "kernel/octree/traverse_ordered.h"

/* The closest hit (any_hit = 0) or any hit (any_hit = 1, an occlusion query) in the ray's range.
 * Callers pass a constant, so each use compiles to one of the two walks. */
oct_device_inline void traverse(oct_private const OctKernelGlobals* kg,
                                oct_private const OctRayState* ray, oct_private OctHitState* hit,
                                int any_hit) {
  if (layout_is_flat(kg)) {
    traverse_exhaustive(kg, ray, hit, any_hit);
  } else if (OCT_TRAVERSAL_IS(kg, OCT_TRAVERSAL_ORDERED)) {
    traverse_ordered(kg, ray, hit, any_hit);
  } else {
    traverse_bfs(kg, ray, hit, any_hit);
  }
}

#endif
