/* The CUDA entry body, included once per kernel variant by the files CMake generates from
 * entry_variant.cu.in (each defines OCT_CUDA_VARIANT, OCT_LAYOUT_FIXED, OCT_TRAVERSAL_FIXED and,
 * unless generic, OCT_FEATURES_FIXED first). Thin on purpose (DESIGN.md section 3): compat +
 * globals + the shared kernel (inside namespace octrace, as on the host, so the launchers of
 * launch.h take the same typed structs), then __global__ wrappers that compute a thread's pixel or
 * ray and call the shared entry bodies. One thread per pixel in
 * block_x x block_y blocks, 8x8 by default (thesis Annex C). */
#ifndef OCT_CUDA_VARIANT
#error "OCT_CUDA_VARIANT must name the variant (see backends/cuda/kernel/entry_variant.cu.in)"
#endif

#include "compat.h"

namespace octrace {
#include "globals.h"
/* clang-format off */
#include "kernel/kernel.h"
/* clang-format on */
} /* namespace octrace */

#include "../launch.h"

#define OCT_CUDA_CAT2(a, b) a##b
#define OCT_CUDA_CAT(a, b) OCT_CUDA_CAT2(a, b)

namespace {

using octrace::OctFrame;
using octrace::OctHit;
using octrace::OctKernelGlobals;
using octrace::OctPixel;
using octrace::OctRay;

/* The globals struct arrives by value in the kernel's parameter space; __grid_constant__ lets the
 * shared code take its address without a per-thread copy. */
__global__ void oct_cuda_render(const __grid_constant__ OctKernelGlobals kg, const OctFrame frame,
                                OctPixel* out) {
  const uint32_t x = blockIdx.x * blockDim.x + threadIdx.x;
  const uint32_t row = blockIdx.y * blockDim.y + threadIdx.y;
  octrace::entry_render_pixel(&kg, frame, x, row, out);
}

__global__ void oct_cuda_trace(const __grid_constant__ OctKernelGlobals kg, const OctRay* rays,
                               uint32_t count, OctHit* out) {
  const uint32_t i = blockIdx.x * blockDim.x + threadIdx.x;
  if (i < count) octrace::entry_trace_ray(&kg, rays, i, out);
}

} /* namespace */

namespace octrace::cuda_detail {

int OCT_CUDA_CAT(render_, OCT_CUDA_VARIANT)(const OctKernelGlobals& kg, const OctFrame& frame,
                                            OctPixel* pixels, LaunchShape shape) {
  const dim3 block(shape.block_x, shape.block_y);
  const dim3 grid((frame.width + shape.block_x - 1u) / shape.block_x,
                  (frame.row_count + shape.block_y - 1u) / shape.block_y);
  oct_cuda_render<<<grid, block>>>(kg, frame, pixels);
  return static_cast<int>(cudaGetLastError());
}

int OCT_CUDA_CAT(trace_, OCT_CUDA_VARIANT)(const OctKernelGlobals& kg, const OctRay* rays,
                                           uint32_t count, OctHit* hits, LaunchShape shape) {
  const uint32_t threads = shape.block_x * shape.block_y;
  const dim3 block(threads);
  const dim3 grid((count + threads - 1u) / threads);
  oct_cuda_trace<<<grid, block>>>(kg, rays, count, hits);
  return static_cast<int>(cudaGetLastError());
}

int OCT_CUDA_CAT(attributes_, OCT_CUDA_VARIANT)(KernelAttributes* out) {
  cudaFuncAttributes render{}, trace{};
  cudaError_t e = cudaFuncGetAttributes(&render, oct_cuda_render);
  if (e == cudaSuccess) e = cudaFuncGetAttributes(&trace, oct_cuda_trace);
  if (e != cudaSuccess) return static_cast<int>(e);
  out->max_threads_render = render.maxThreadsPerBlock;
  out->max_threads_trace = trace.maxThreadsPerBlock;
  out->local_bytes_render = static_cast<int>(render.localSizeBytes);
  out->registers_render = render.numRegs;
  return 0;
}

} /* namespace octrace::cuda_detail */
