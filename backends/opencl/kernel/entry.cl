/* The OpenCL program: compat and globals for OpenCL C 1.2, the shared kernel, and thin __kernel
 * wrappers around its entry bodies. octrace_embed_kernel flattens this file and its includes into
 * the one source string the backend builds (rules in backends/opencl/kernel_source.h); the
 * kernels' argument lists follow OCT_ALL_BUFFERS, which the host's clSetKernelArg indices follow
 * too (opencl_launch.h).
 *
 * Argument order of oct_render and oct_trace: one __global pointer per OCT_ALL_BUFFERS entry,
 * then the OctSceneInfo by value, then the per-call arguments. */
#include "compat.h"
#include "globals.h"
#include "kernel/kernel.h"

#define OCT_X_CL_BUFFER_PARAM(type, name) oct_global const type *name,
#define OCT_X_CL_BUFFER_BIND(type, name) kg.name = name;

/* One work item per pixel, in work groups of --block (8x8 by default) over a range padded to whole
 * groups; entry_render_pixel returns at once outside the frame. */
__kernel void oct_render(OCT_ALL_BUFFERS(OCT_X_CL_BUFFER_PARAM) OctSceneInfo info, OctFrame frame,
                         __global OctPixel* out) {
  OctKernelGlobals kg;
  OCT_ALL_BUFFERS(OCT_X_CL_BUFFER_BIND)
  kg.info = info;
  entry_render_pixel(&kg, frame, (uint32_t)get_global_id(0), (uint32_t)get_global_id(1), out);
}

/* One work item per ray. The host pads the NDRange to whole work-groups (an explicit local size,
 * opencl_launch.h), so the work items past the last ray return before reading one. */
__kernel void oct_trace(OCT_ALL_BUFFERS(OCT_X_CL_BUFFER_PARAM) OctSceneInfo info,
                        __global const OctRay* rays, __global OctHit* out, uint count) {
  if (get_global_id(0) >= count) return;
  OctKernelGlobals kg;
  OCT_ALL_BUFFERS(OCT_X_CL_BUFFER_BIND)
  kg.info = info;
  entry_trace_ray(&kg, rays, (uint32_t)get_global_id(0), out);
}

/* The packet forms, for a CPU device (opencl_backend.cpp chooses): PoCL runs a work item per ray
 * one lane at a time, since it cannot vectorize a walk across work items, while a packet's
 * eight-wide loops become vector code within its work item (octree/traverse_packet.h). The same
 * pixels and records as the one-ray kernels, bit for bit.
 *
 * One work item per OCT_PACKET_LANES pixels of a row: work item (i, row) renders pixels
 * i * OCT_PACKET_LANES onwards; entry_render_packet returns at once outside the frame. */
__kernel void oct_render_packets(OCT_ALL_BUFFERS(OCT_X_CL_BUFFER_PARAM) OctSceneInfo info,
                                 OctFrame frame, __global OctPixel* out) {
  OctKernelGlobals kg;
  OCT_ALL_BUFFERS(OCT_X_CL_BUFFER_BIND)
  kg.info = info;
  entry_render_packet(&kg, frame, (uint32_t)get_global_id(0) * OCT_PACKET_LANES,
                      (uint32_t)get_global_id(1), OCT_PACKET_LANES, out);
}

/* One work item per OCT_PACKET_LANES rays (the last one's packet may be short). */
__kernel void oct_trace_packets(OCT_ALL_BUFFERS(OCT_X_CL_BUFFER_PARAM) OctSceneInfo info,
                                __global const OctRay* rays, __global OctHit* out, uint count) {
  uint32_t first = (uint32_t)get_global_id(0) * OCT_PACKET_LANES;
  if (first >= count) return;
  OctKernelGlobals kg;
  OCT_ALL_BUFFERS(OCT_X_CL_BUFFER_BIND)
  kg.info = info;
  entry_trace_packet(&kg, rays, first, count - first, out);
}

/* A single work item writes the struct sizes and offsets (core/kernel/probe.h). */
__kernel void oct_probe(__global uint32_t* out) { entry_probe(out); }

#undef OCT_X_CL_BUFFER_PARAM
#undef OCT_X_CL_BUFFER_BIND
