// Host C++ view of the shared kernel language, for code that compiles kernel functions: the TBB
// backend (its kernel/compat.h is this file, because TBB runs the kernel as host C++) and
// octrace/host_kernel.h. Kernel functions get internal linkage (each TBB variant compiles them
// with different constants, so they must not merge), the qualifiers vanish, float4 is
// octrace::float4 (the kernel is included inside namespace octrace), and the scalar math maps to
// <cmath>. No public header includes this file.
#pragma once

#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "octrace/float4.h"

#if defined(__AVX2__)
#include <immintrin.h>
#endif

#define oct_device_inline static inline
// For the few functions a packet's per-lane loops call (octree/traverse_packet.h): GCC vectorizes
// such a loop only if the call is inlined, and its heuristics left the full triangle and sphere
// tests out of line in the x86-64-v3 copies (one scalar call per lane; docs/decisions.md).
#define oct_device_inline_always static inline __attribute__((always_inline))
// For the packet walk itself (traverse_packet): GCC inlined it into its caller together with the
// packet's setup, and the trace was then 3% to 5% slower (docs/decisions.md).
#define oct_device_noinline static __attribute__((noinline))
#define oct_global
#define oct_private
#define OCT_STATIC_ASSERT(cond, name) static_assert(cond, #name)
#define OCT_INFINITY INFINITY
#define oct_offsetof(T, f) offsetof(T, f)

// Every helper here has internal linkage, as the kernel's functions do: the baseline and
// x86-64-v3 kernel copies compile this file each for their own ISA, and a shared out-of-line copy
// would run one copy's instructions in the other.
static inline float oct_sqrtf(float v) { return std::sqrt(v); }
static inline float oct_fabsf(float v) { return std::fabs(v); }
static inline float oct_fmaf(float a, float b, float c) { return std::fma(a, b, c); }
static inline float oct_powf(float a, float b) { return std::pow(a, b); }
static inline int oct_isfinite(float v) { return std::isfinite(v) ? 1 : 0; }
static inline int oct_isnan(float v) { return std::isnan(v) ? 1 : 0; }
static inline std::uint32_t oct_float_as_uint(float v) { return std::bit_cast<std::uint32_t>(v); }
static inline float oct_uint_as_float(std::uint32_t v) { return std::bit_cast<float>(v); }
static inline std::uint32_t oct_popcount(std::uint32_t v) {
  return static_cast<std::uint32_t>(std::popcount(v));
}

// The one-ray leaf test's blocks of eight triangles (octree/sparse/corners.h, leaf_test.h): on the
// host their eight-wide loops are vector code.
#define OCT_HAVE_LEAF_BLOCKS 1

#if defined(__AVX2__)
// octree/traverse_packet.h's oct_lane_bits8 as one movemask, where GCC builds the portable loop's
// mask as a chain of shifts and ors.
#define OCT_HAVE_LANE_BITS8 1
static inline std::uint32_t oct_lane_bits8(const std::int32_t* flag) {
  __m256i v = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(flag));
  return static_cast<std::uint32_t>(_mm256_movemask_ps(_mm256_castsi256_ps(v)));
}
#endif
