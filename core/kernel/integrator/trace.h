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

/* The closest hits of the rays of a packet (in->count of them, at most OCT_PACKET_LANES) into
 * hits[0 .. count - 1], which the caller initialised (hit_init); a ray that ray_is_valid refuses
 * keeps its initial hit. With the ordered traversal, rays whose directions share their signs walk
 * the tree as one packet (octree/traverse_packet.h); otherwise, with every other traversal, and
 * for a single ray, each walks alone. Either way each lane's hit, counters included, is
 * trace_closest's for its ray, bit for bit (traverse_packet.h), except the ray counter, which the
 * caller keeps. For a backend whose work items are CPU threads with SIMD registers (the TBB
 * backend); OpenCL and CUDA trace one ray per work item and let the device spread work items over
 * its lanes. */
oct_device_inline void trace_closest_packet(oct_private const OctKernelGlobals* kg,
                                            oct_private const OctPacketRays* in,
                                            oct_private OctHitState* hits) {
  OctPacket pk;
  packet_setup(kg, in, &pk);
  if (pk.live == 0u) return;
  if (in->count > 1u && pk.together && !layout_is_flat(kg) &&
      OCT_TRAVERSAL_IS(kg, OCT_TRAVERSAL_ORDERED)) {
    traverse_packet(kg, &pk, hits);
    return;
  }
  for (int l = 0; l < OCT_PACKET_LANES; ++l)
    if ((pk.live >> l) & 1u) {
      OctRayState r = packet_lane_ray(&pk, l);
      traverse(kg, &r, &hits[l], 0);
    }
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
