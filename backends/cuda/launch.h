// The seam between the host backend (g++) and the nvcc-compiled entry files. Both sides name the
// same shared structs, octrace::OctKernelGlobals and friends: the host defines them with
// octrace::float4 (octrace/kernel_types.h), an entry file with CUDA's float4 (the kernel is
// included inside namespace octrace there), and the two float4s have the same bytes, which the
// probe test checks field by field on the device. So the launchers take the structs by reference,
// typed, and pass them to the kernels by value; nothing crosses as void* or is copied by a magic
// size. Results come back as cudaError_t values in an int, which cuda_api.h turns into exceptions.
#pragma once

#include <cstddef>
#include <cstdint>

namespace octrace {
struct OctKernelGlobals;
struct OctFrame;
struct OctPixel;
struct OctRay;
struct OctHit;
}  // namespace octrace

namespace octrace::cuda_detail {

struct LaunchShape {
  std::uint32_t block_x = 8, block_y = 8;  // threads per block: block_x x block_y (render),
                                           // block_x * block_y (trace)
};

struct KernelAttributes {
  int max_threads_render = 0;  // cudaFuncAttributes::maxThreadsPerBlock
  int max_threads_trace = 0;
  int local_bytes_render = 0;  // per-thread local memory (the BFS queue lives there)
  int registers_render = 0;
};

// One compiled variant, one per entry of octrace::kernel_variants() and in its order. Each
// function returns a cudaError_t; the launches return cudaGetLastError() after the launch, without
// synchronising. `pixels`, `rays` and `hits` are device pointers.
struct KernelVariantFns {
  int (*render)(const OctKernelGlobals& kg, const OctFrame& frame, OctPixel* pixels,
                LaunchShape shape);
  int (*trace)(const OctKernelGlobals& kg, const OctRay* rays, std::uint32_t count, OctHit* hits,
               LaunchShape shape);
  int (*attributes)(KernelAttributes* out);
};

// The table, generated from the variant list (cuda_variants.cpp).
const KernelVariantFns* kernel_variant_fns(std::size_t* count);

// The display kernel (kernel/display.cu): `count` rendered pixels to RGBA8 bytes at `rgba` through
// oct_srgb8_encode over `thresholds` (octrace::srgb8_thresholds() in device memory), and their ray
// counts summed into counts[0..3] (primary, shadow, reflection, refraction; cleared first). All
// pointers are device pointers; returns a cudaError_t without synchronising.
int display_launch(const OctPixel* pixels, std::uint32_t count, const float* thresholds, void* rgba,
                   unsigned long long* counts);

// Runs core/kernel/entry/probe.h's entry_probe in one thread into device memory `out` of `capacity`
// words; returns cudaErrorInvalidValue when capacity is smaller than probe_word_count().
int probe_launch(std::uint32_t* out, std::uint32_t capacity);
std::uint32_t probe_word_count();

}  // namespace octrace::cuda_detail
