/* Entry bodies shared by every backend: each backend's entry file wraps these in a __kernel, a
 * __global__ or a tbb::parallel_for over tiles, and does nothing else. */
#ifndef OCT_KERNEL_ENTRY_ENTRY_H
#define OCT_KERNEL_ENTRY_ENTRY_H

#include "kernel/base/kernel_globals.h"
#include "kernel/base/vec3.h"
#include "kernel/camera/camera.h"
#include "kernel/integrator/path.h"
#include "kernel/integrator/trace.h"

/* One pixel of a frame: the mean of the Whitted paths (integrator/path.h) of its frame.spp primary
 * rays (camera/camera.h). (x, row) is the pixel's place in the launch's band, image pixel
 * (x, frame.first_row + row); out holds the band's width x row_count pixels. */
oct_device_inline void entry_render_pixel(oct_private const OctKernelGlobals* kg, OctFrame frame,
                                          uint32_t x, uint32_t row, oct_global OctPixel* out) {
  if (x >= frame.width || row >= frame.row_count) return;
  uint32_t y = frame.first_row + row;
  if (y >= frame.height) return;
  OctVec3 org = vec3_from_float4(frame.eye);
  OctPixel px;
  px.rays_primary = 0u;
  px.rays_shadow = 0u;
  px.rays_reflection = 0u;
  px.rays_refraction = 0u;
  px.pad0 = 0u;
  px.pad1 = 0u;
  px.pad2 = 0u;
  OctHitState hit = hit_init();
  OctVec3 color = path_radiance(kg, frame, org, camera_sample_dir(frame, x, y, 0u), &hit, &px);
  /* More samples add to the colour and the ray counters; the hit record (and with it the nodes
   * and primitives per ray) stays sample 0's, the ray that camera_rays() gives the host. */
  for (uint32_t s = 1u; s < frame.spp; ++s) {
    OctHitState other = hit_init();
    color = vec3_add(color,
                     path_radiance(kg, frame, org, camera_sample_dir(frame, x, y, s), &other, &px));
  }
  if (frame.spp > 1u) color = vec3_scale(color, 1.0f / (float)frame.spp);
  px.color.x = color.x;
  px.color.y = color.y;
  px.color.z = color.z;
  px.color.w = 1.0f;
  px.hit.prim = hit.prim;
  px.hit.t = hit.prim >= 0 ? hit.t : OCT_INFINITY;
  px.hit.nodes_visited = hit.nodes_visited;
  px.hit.flags = hit.flags;
  px.prims_tested = hit.prims_tested;
  out[row * frame.width + x] = px;
}

/* One ray of a user-supplied set (octrace trace, conformance tests); i must be below the set's
 * size, which the backend's wrapper checks. */
oct_device_inline void entry_trace_ray(oct_private const OctKernelGlobals* kg,
                                       oct_global const OctRay* rays, uint32_t i,
                                       oct_global OctHit* out) {
  OctRay r = rays[i];
  uint32_t traced = 0u;
  OctHitState hit = trace_closest(kg, vec3_make(r.org_tmin.x, r.org_tmin.y, r.org_tmin.z),
                                  vec3_make(r.dir_tmax.x, r.dir_tmax.y, r.dir_tmax.z), r.org_tmin.w,
                                  r.dir_tmax.w, &traced);
  OctHit h;
  h.prim = hit.prim;
  h.t = hit.prim >= 0 ? hit.t : OCT_INFINITY;
  h.nodes_visited = hit.nodes_visited;
  h.flags = hit.flags;
  out[i] = h;
}

#endif
