/* The CUDA probe entry: compat + globals + the shared kernel, and a one-thread __global__ wrapper
 * around core/kernel/probe.h's entry_probe, so a test can compare nvcc's sizes and offsets of the
 * shared structs with the host's. Layout and features do not change struct layout, so the probe is
 * compiled once, generic. */
#include "compat.h"

namespace octrace {
#include "globals.h"
/* clang-format off */
#include "kernel/kernel.h"
/* clang-format on */
} /* namespace octrace */

#include "../launch.h"

namespace {

#define OCT_CUDA_COUNT_STRUCT(T) +1u
#define OCT_CUDA_COUNT_FIELD(T, f) +1u
constexpr uint32_t kProbeWords =
    0u OCT_PROBE_STRUCTS(OCT_CUDA_COUNT_STRUCT) OCT_PROBE_FIELDS(OCT_CUDA_COUNT_FIELD);
#undef OCT_CUDA_COUNT_STRUCT
#undef OCT_CUDA_COUNT_FIELD

__global__ void oct_cuda_probe(uint32_t* out) {
  if (blockIdx.x == 0 && threadIdx.x == 0) octrace::entry_probe(out);
}

} /* namespace */

namespace octrace::cuda_detail {

std::uint32_t probe_word_count() { return kProbeWords; }

int probe_launch(std::uint32_t* out, std::uint32_t capacity) {
  if (capacity < kProbeWords) return static_cast<int>(cudaErrorInvalidValue);
  oct_cuda_probe<<<1, 1>>>(out);
  return static_cast<int>(cudaGetLastError());
}

} /* namespace octrace::cuda_detail */
