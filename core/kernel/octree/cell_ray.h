/* The ray as the octree's cells see it. Node cubes are stored relative to the tree's origin
 * (info.root_origin; CanonicalOctree::origin on the host), so that a scene far from the world
 * origin gets cells as fine and as tight as in place: float cells cannot be finer than the float
 * spacing where they lie (2^-10 at 1e4), and the host's margins no longer grow with the world
 * coordinates (core/src/octree_cells.cpp). A traversal tests cubes with a copy of the ray whose
 * origin is moved into that frame, and primitives with the ray itself; the distances t are the
 * same in both frames.
 *
 * For a tree whose origin is 0 (every scene near the world origin) the copy is the ray bit for
 * bit. For a ray starting near the scene (a camera framing it, a secondary ray leaving it) the
 * subtraction is exact (Sterbenz). From farther away it rounds the origin by at most half an ulp
 * of its distance from the tree's origin, on the scale of the kernel's own rounding in the
 * primitive tests of such a ray, whose vertices it subtracts from the same origin. */
#ifndef OCT_KERNEL_OCTREE_CELL_RAY_H
#define OCT_KERNEL_OCTREE_CELL_RAY_H

#include "kernel/base/kernel_globals.h"
#include "kernel/base/variant.h"
#include "kernel/base/vec3.h"
#include "kernel/geom/ray.h"

/* ray_setup plus the scene's slab choice: --box plain drops the far-distance widening. Every
 * traced ray is set up by it (integrator/trace.h, octree/traverse_packet.h). */
oct_device_inline OctRayState trace_ray_setup(oct_private const OctKernelGlobals* kg, OctVec3 org,
                                              OctVec3 dir, float tmin, float tmax) {
  OctRayState ray = ray_setup(org, dir, tmin, tmax);
  if (OCT_HAS_FEATURE(&kg->info, OCT_ACCURACY_BOX_PLAIN)) ray.far_scale = 1.0f;
  return ray;
}

oct_device_inline OctRayState octree_cell_ray(oct_private const OctKernelGlobals* kg,
                                              oct_private const OctRayState* ray) {
  OctRayState r = *ray;
  float4 o = kg->info.root_origin;
  r.org = vec3_sub(ray->org, vec3_make(o.x, o.y, o.z));
  return r;
}

#endif
