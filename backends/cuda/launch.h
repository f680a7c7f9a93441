// The seam between the host backend and the nvcc-compiled entry files. The host's shared structs
// use kernel_compat_host.h's float4 and the device's use CUDA's, and the two definitions cannot meet
// in one translation unit, so this header uses neither: kernel arguments cross as bytes (the probe
// test proves both compilers lay them out alike) and results come back as cudaError_t values in an
// int, which cuda_api.h turns into exceptions.
#pragma once

#include <cstddef>
#include <cstdint>

namespace octrace::cuda_detail {

// sizeof(OctKernelGlobals): seven 8-byte buffer pointers padded to 64, then the 80-byte
// OctSceneInfo. Both sides static_assert it, so a new buffer or info field cannot slip through.
inline constexpr std::size_t kKernelGlobalsBytes = 144;
inline constexpr std::size_t kKernelGlobalsInfoOffset = 64;

struct RenderArgs {
  const void* kg;     // an OctKernelGlobals of device pointers, kKernelGlobalsBytes
  const void* frame;  // an OctFrame, passed by value to the kernel
  void* pixels;       // device OctPixel[width * height]
  std::uint32_t width, height;
  std::uint32_t block_x, block_y;
};

struct TraceArgs {
  const void* kg;
  const void* rays;  // device OctRay[count]
  void* hits;        // device OctHit[count]
  std::uint32_t count;
  std::uint32_t block;  // threads per block
};

struct KernelAttributes {
  int max_threads_render = 0;  // cudaFuncAttributes::maxThreadsPerBlock
  int max_threads_trace = 0;
  int local_bytes_render = 0;  // per-thread local memory (the BFS queue lives there)
  int registers_render = 0;
};

// One compiled variant: a layout fixed at build time and either a fixed feature mask or the
// generic run-time mask. Each function returns a cudaError_t; the launches return
// cudaGetLastError() after the launch, without synchronising.
struct KernelVariant {
  const char* name;        // e.g. "linear_tri"
  std::uint32_t layout;    // OCT_LAYOUT_*
  std::uint32_t features;  // the fixed mask; OCT_FEATURE_ALL for the generic variant
  bool generic;            // reads the scene's mask at run time; covers every scene
  int (*render)(const RenderArgs& args);
  int (*trace)(const TraceArgs& args);
  int (*attributes)(KernelAttributes* out);
};

// Every compiled variant (generated from backends/cuda/CMakeLists.txt's lists).
const KernelVariant* kernel_variants(std::size_t* count);

// The variant for a layout: the compiled fixed mask with the fewest bits that covers `features`
// (features & ~mask == 0), else the layout's generic variant; nullptr when the layout has none.
const KernelVariant* choose_variant(std::uint32_t layout, std::uint32_t features);

// Runs kernel/probe.h's entry_probe in one thread into device memory `out` of `capacity` words;
// returns cudaErrorInvalidValue when capacity is smaller than probe_word_count().
int probe_launch(std::uint32_t* out, std::uint32_t capacity);
std::uint32_t probe_word_count();

}  // namespace octrace::cuda_detail
