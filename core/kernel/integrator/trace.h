/* The two ray queries of the integrator, through the scene's layout and traversal: the closest hit
 * and occlusion (any hit, with an early exit at the first blocker). Every call is one traced ray
 * and bumps the caller's counter for that ray type (an OctPixel field), so the ray counts in the
 * stats are counts of rays actually traced, not values written beside them. */
#ifndef OCT_KERNEL_INTEGRATOR_TRACE_H
#define OCT_KERNEL_INTEGRATOR_TRACE_H

#include "kernel/base/kernel_globals.h"
#include "kernel/base/variant.h"
#include "kernel/base/vec3.h"
#include "kernel/geom/hit.h"
#include "kernel/geom/ray.h"
#include "kernel/octree/traverse.h"
#include "kernel/octree/traverse_packet.h"

/* ray_setup plus the scene's slab choice: --box plain drops the far-distance widening. */
oct_device_inline OctRayState trace_ray_setup(oct_private const OctKernelGlobals* kg, OctVec3 org,
                                              OctVec3 dir, float tmin, float tmax) {
  OctRayState ray = ray_setup(org, dir, tmin, tmax);
  if (OCT_HAS_FEATURE(&kg->info, OCT_ACCURACY_BOX_PLAIN)) ray.far_scale = 1.0f;
  return ray;
}

oct_device_inline OctHitState trace_closest(oct_private const OctKernelGlobals* kg, OctVec3 org,
                                            OctVec3 dir, float tmin, float tmax,
                                            oct_private uint32_t* ray_counter) {
  OctHitState hit = hit_init();
  *ray_counter += 1u;
  if (!ray_is_valid(org, dir, tmin, tmax)) return hit;
  OctRayState ray = trace_ray_setup(kg, org, dir, tmin, tmax);
  traverse(kg, &ray, &hit, 0);
  return hit;
}

/* The closest hits of lanes 0 .. count - 1 (count at most OCT_PACKET_LANES) of a packet: lane l
 * holds a ray when bit l of live is set, set up in rays[l] (trace_ray_setup of a ray that
 * ray_is_valid accepts), and its hit goes to hits[l], which the caller initialised (hit_init).
 * With the ordered traversal, rays whose directions share their signs walk the tree as one packet
 * (octree/traverse_packet.h); otherwise, with every other traversal, and for a single ray, each
 * walks alone. Either way each lane's hit, counters included, is trace_closest's for its ray, bit
 * for bit (traverse_packet.h). For a backend whose work items are CPU threads with SIMD
 * registers (the TBB backend); OpenCL and CUDA trace one ray per work item and let the device
 * spread work items over its lanes. */
oct_device_inline void trace_closest_packet(oct_private const OctKernelGlobals* kg,
                                            oct_private const OctRayState* rays, uint32_t live,
                                            uint32_t count, oct_private OctHitState* hits) {
  OctPacket pk;
  if (count > 1u && !layout_is_flat(kg) && OCT_TRAVERSAL_IS(kg, OCT_TRAVERSAL_ORDERED) &&
      packet_setup(kg, rays, live, &pk)) {
    traverse_packet(kg, rays, &pk, hits);
    return;
  }
  for (uint32_t l = 0u; l < count; ++l)
    if ((live >> l) & 1u) traverse(kg, &rays[l], &hits[l], 0);
}

/* 1 when some primitive is hit in (tmin, tmax). */
oct_device_inline int trace_occluded(oct_private const OctKernelGlobals* kg, OctVec3 org,
                                     OctVec3 dir, float tmin, float tmax,
                                     oct_private uint32_t* ray_counter) {
  OctHitState hit = hit_init();
  *ray_counter += 1u;
  if (!ray_is_valid(org, dir, tmin, tmax)) return 0;
  OctRayState ray = trace_ray_setup(kg, org, dir, tmin, tmax);
  traverse(kg, &ray, &hit, 1);
  return hit.prim >= 0;
}

#endif
