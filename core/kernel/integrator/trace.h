/* Closest hit of one ray through the scene's layout and traversal. Every call is one traced ray
 * and bumps the caller's counter for that ray type (an OctPixel field), so the ray counts in the
 * stats are counts of rays actually traced, not values written beside them. */
#ifndef OCT_KERNEL_INTEGRATOR_TRACE_H
#define OCT_KERNEL_INTEGRATOR_TRACE_H

#include "kernel/base/kernel_globals.h"
#include "kernel/base/vec3.h"
#include "kernel/geom/hit.h"
#include "kernel/geom/ray.h"
#include "kernel/octree/traverse.h"

oct_device_inline OctHitState trace_closest(oct_private const OctKernelGlobals *kg, OctVec3 org,
                                            OctVec3 dir, float tmin, float tmax,
                                            oct_private uint32_t *ray_counter) {
  OctHitState hit = hit_init();
  *ray_counter += 1u;
  if (!ray_is_valid(org, dir, tmin, tmax)) return hit;
  OctRayState ray = ray_setup(org, dir, tmin, tmax);
  traverse_closest(kg, &ray, &hit);
  return hit;
}

#endif
