/* Entry bodies shared by every backend: each backend's entry file wraps these in a __kernel, a
 * __global__ or a tbb::parallel_for over tiles, and does nothing else. */
#ifndef OCT_KERNEL_ENTRY_ENTRY_H
#define OCT_KERNEL_ENTRY_ENTRY_H

#include "kernel/base/kernel_globals.h"
#include "kernel/base/vec3.h"
#include "kernel/camera/camera.h"
#include "kernel/integrator/path.h"
#include "kernel/integrator/trace.h"

/* The record `trace` hands back for a ray's closest hit, and a pixel keeps for its primary ray. */
oct_device_inline OctHit entry_hit_record(oct_private const OctHitState* hit) {
  OctHit h;
  h.prim = hit->prim;
  h.t = hit->prim >= 0 ? hit->t : OCT_INFINITY;
  h.nodes_visited = hit->nodes_visited;
  h.flags = hit->flags;
  return h;
}

/* One pixel of a frame: the mean of the Whitted paths (integrator/path.h) of its frame.spp primary
 * rays (camera/camera.h). (x, row) is the pixel's place in the launch's band, image pixel
 * (x, frame.first_row + row); out holds the band's width x row_count pixels. With primary_traced,
 * `primary` is the closest hit of the pixel's sample-0 ray, already traced (entry_render_packet);
 * else it is traced here. */
oct_device_inline void entry_render_pixel_traced(oct_private const OctKernelGlobals* kg,
                                                 OctFrame frame, uint32_t x, uint32_t row,
                                                 oct_global OctPixel* out, OctHitState primary,
                                                 int primary_traced) {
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
  OctHitState hit = primary;
  OctVec3 color =
      path_radiance(kg, frame, org, camera_sample_dir(frame, x, y, 0u), &hit, primary_traced, &px);
  /* More samples add to the colour and the ray counters; the hit record (and with it the nodes
   * and primitives per ray) stays sample 0's, the ray that camera_rays() gives the host. */
  for (uint32_t s = 1u; s < frame.spp; ++s) {
    OctHitState other = hit_init();
    color = vec3_add(
        color, path_radiance(kg, frame, org, camera_sample_dir(frame, x, y, s), &other, 0, &px));
  }
  if (frame.spp > 1u) color = vec3_scale(color, 1.0f / (float)frame.spp);
  px.color.x = color.x;
  px.color.y = color.y;
  px.color.z = color.z;
  px.color.w = 1.0f;
  px.hit = entry_hit_record(&hit);
  px.prims_tested = hit.prims_tested;
  out[row * frame.width + x] = px;
}

oct_device_inline void entry_render_pixel(oct_private const OctKernelGlobals* kg, OctFrame frame,
                                          uint32_t x, uint32_t row, oct_global OctPixel* out) {
  entry_render_pixel_traced(kg, frame, x, row, out, hit_init(), 0);
}

/* Pixels x0 .. x0 + count - 1 of a row (count at most OCT_PACKET_LANES, clipped to the frame), as
 * entry_render_pixel renders them, their sample-0 rays traced as one packet
 * (trace_closest_packet): the same pixels, bit for bit. */
oct_device_inline void entry_render_packet(oct_private const OctKernelGlobals* kg, OctFrame frame,
                                           uint32_t x0, uint32_t row, uint32_t count,
                                           oct_global OctPixel* out) {
  OctPacketRays in;
  OctHitState hs[OCT_PACKET_LANES];
  if (x0 >= frame.width || row >= frame.row_count || frame.first_row + row >= frame.height) return;
  if (count > frame.width - x0) count = frame.width - x0;
  if (count > OCT_PACKET_LANES) count = OCT_PACKET_LANES;
  in.count = count;
  for (uint32_t l = 0u; l < OCT_PACKET_LANES; ++l) {
    OctVec3 dir = camera_sample_dir(frame, x0 + (l < count ? l : 0u), frame.first_row + row, 0u);
    hs[l] = hit_init();
    in.org[0][l] = frame.eye.x;
    in.org[1][l] = frame.eye.y;
    in.org[2][l] = frame.eye.z;
    in.dir[0][l] = dir.x;
    in.dir[1][l] = dir.y;
    in.dir[2][l] = dir.z;
    in.tmin[l] = 0.0f;
    in.tmax[l] = OCT_INFINITY;
  }
  trace_closest_packet(kg, &in, hs);
  for (uint32_t l = 0u; l < count; ++l)
    entry_render_pixel_traced(kg, frame, x0 + l, row, out, hs[l], 1);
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
  out[i] = entry_hit_record(&hit);
}

/* Rays first .. first + count - 1 of a user-supplied set (count at most OCT_PACKET_LANES) as
 * entry_trace_ray traces them, as one packet (trace_closest_packet): the same records, bit for
 * bit. */
oct_device_inline void entry_trace_packet(oct_private const OctKernelGlobals* kg,
                                          oct_global const OctRay* rays, uint32_t first,
                                          uint32_t count, oct_global OctHit* out) {
  OctPacketRays in;
  OctHitState hs[OCT_PACKET_LANES];
  if (count > OCT_PACKET_LANES) count = OCT_PACKET_LANES;
  in.count = count;
  for (uint32_t l = 0u; l < OCT_PACKET_LANES; ++l) {
    OctRay r = rays[first + (l < count ? l : 0u)];
    hs[l] = hit_init();
    in.org[0][l] = r.org_tmin.x;
    in.org[1][l] = r.org_tmin.y;
    in.org[2][l] = r.org_tmin.z;
    in.dir[0][l] = r.dir_tmax.x;
    in.dir[1][l] = r.dir_tmax.y;
    in.dir[2][l] = r.dir_tmax.z;
    in.tmin[l] = r.org_tmin.w;
    in.tmax[l] = r.dir_tmax.w;
  }
  trace_closest_packet(kg, &in, hs);
  for (uint32_t l = 0u; l < count; ++l) out[first + l] = entry_hit_record(&hs[l]);
}

#endif
