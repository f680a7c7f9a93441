/* CUDA view of the shared kernel language (DESIGN.md section 3), the analogue of
 * core/include/octrace/kernel_compat_host.h. Read by nvcc only, from the entry files.
 *
 * - Kernel functions are device-only, forced inline and internal to each translation unit: every
 *   variant compiles them with its own OCT_LAYOUT_FIXED / OCT_FEATURES_FIXED, so copies from
 *   different variants must never merge.
 * - Buffers are plain generic pointers into device global memory, so the address-space qualifiers
 *   vanish as they do on the host.
 * - float4 is CUDA's built-in vector type: 16 bytes, 16-byte aligned, fields x y z w, the same
 *   bytes as the host's struct (the probe test compares them).
 * - Scalar math maps to the IEEE-exact CUDA functions. The backend compiles with --fmad=false,
 *   --prec-div=true, --prec-sqrt=true and --ftz=false, so a*b+c is never contracted, division and
 *   sqrtf round correctly, and denormals survive, as on the host (-ffp-contract=off). fmaf is the
 *   explicit fused operation that oct_difference_of_products asks for on every backend. */
#ifndef OCT_CUDA_KERNEL_COMPAT_H
#define OCT_CUDA_KERNEL_COMPAT_H

#include <cuda_runtime.h>

#include <cmath>
#include <cstddef>
#include <cstdint>

#define oct_device_inline static __device__ __forceinline__
#define oct_device_inline_always static __device__ __forceinline__
/* The host's out-of-line packet walk (kernel_compat_host.h); no CUDA entry calls it. */
#define oct_device_noinline static __device__ __forceinline__
#define oct_global
#define oct_private
#define OCT_STATIC_ASSERT(cond, name) static_assert(cond, #name)
#define OCT_INFINITY __int_as_float(0x7f800000)
#define oct_offsetof(T, f) offsetof(T, f)

static_assert(sizeof(float4) == 16 && alignof(float4) == 16, "CUDA float4 must match the host's");

oct_device_inline float oct_sqrtf(float v) { return sqrtf(v); }
oct_device_inline float oct_fabsf(float v) { return fabsf(v); }
oct_device_inline float oct_fmaf(float a, float b, float c) { return fmaf(a, b, c); }
oct_device_inline float oct_powf(float a, float b) { return powf(a, b); }
oct_device_inline int oct_isfinite(float v) { return isfinite(v) ? 1 : 0; }
oct_device_inline int oct_isnan(float v) { return isnan(v) ? 1 : 0; }
oct_device_inline uint32_t oct_float_as_uint(float v) { return __float_as_uint(v); }
oct_device_inline float oct_uint_as_float(uint32_t v) { return __uint_as_float(v); }
oct_device_inline uint32_t oct_popcount(uint32_t v) { return (uint32_t)__popc(v); }

#endif
