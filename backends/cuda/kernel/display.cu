/* The CUDA display kernel, for the viewer's CUDA-OpenGL interop path (docs/viewer.md): a rendered
 * frame's pixels, already in device memory, become RGBA8 display bytes in a buffer the caller owns
 * (an OpenGL pixel buffer mapped into CUDA), so the image never crosses to the host. Each channel
 * goes through oct_srgb8_encode (core/kernel/display/srgb8.h), the code octrace::to_srgb8 runs on
 * the host, over the same threshold table, so the bytes are those the PNG and the host upload get.
 * The ray counts are summed per block in shared memory, then once per block into four counters. */
#include "compat.h"

namespace octrace {
/* clang-format off */
#include "kernel/base/shared_types.h"
#include "kernel/display/srgb8.h"
/* clang-format on */
} /* namespace octrace */

#include "../launch.h"

namespace {

constexpr unsigned kDisplayThreads = 256;

__global__ void oct_cuda_display(const octrace::OctPixel* pixels, uint32_t count,
                                 const float* thresholds, uchar4* rgba,
                                 unsigned long long* counts) {
  __shared__ unsigned long long block_counts[4];
  if (threadIdx.x < 4) block_counts[threadIdx.x] = 0ull;
  __syncthreads();
  const uint32_t i = blockIdx.x * blockDim.x + threadIdx.x;
  if (i < count) {
    const octrace::OctPixel p = pixels[i];
    rgba[i] = make_uchar4((unsigned char)octrace::oct_srgb8_encode(p.color.x, thresholds),
                          (unsigned char)octrace::oct_srgb8_encode(p.color.y, thresholds),
                          (unsigned char)octrace::oct_srgb8_encode(p.color.z, thresholds),
                          (unsigned char)255);
    atomicAdd(&block_counts[0], (unsigned long long)p.rays_primary);
    atomicAdd(&block_counts[1], (unsigned long long)p.rays_shadow);
    atomicAdd(&block_counts[2], (unsigned long long)p.rays_reflection);
    atomicAdd(&block_counts[3], (unsigned long long)p.rays_refraction);
  }
  __syncthreads();
  if (threadIdx.x < 4 && block_counts[threadIdx.x] != 0ull)
    atomicAdd(&counts[threadIdx.x], block_counts[threadIdx.x]);
}

} /* namespace */

namespace octrace::cuda_detail {

int display_launch(const OctPixel* pixels, std::uint32_t count, const float* thresholds, void* rgba,
                   unsigned long long* counts) {
  const cudaError_t cleared = cudaMemsetAsync(counts, 0, 4 * sizeof(unsigned long long));
  if (cleared != cudaSuccess) return static_cast<int>(cleared);
  if (count == 0) return static_cast<int>(cudaSuccess);
  const unsigned blocks = (count + kDisplayThreads - 1) / kDisplayThreads;
  oct_cuda_display<<<blocks, kDisplayThreads>>>(pixels, count, thresholds,
                                                static_cast<uchar4*>(rgba), counts);
  return static_cast<int>(cudaGetLastError());
}

} /* namespace octrace::cuda_detail */
