/* OpenCL C 1.2 view of the shared kernel language: the analogue of
 * core/include/octrace/kernel_compat_host.h for the program that PoCL (or any OpenCL 1.2 driver)
 * compiles at run time. Everything the shared headers in core/kernel use beyond plain C99 is
 * defined here, mapped to OpenCL builtins where they exist. */
#ifndef OCT_OPENCL_COMPAT_H
#define OCT_OPENCL_COMPAT_H

/* Cross-backend checks need the rounding the source spells out: a*b+c must not be fused into a
 * multiply-add behind the code's back (clang contracts within a statement by default for OpenCL).
 * At file scope the pragma holds for the whole program that follows. Deliberate fused operations
 * go through oct_fmaf. */
#ifdef OCT_FP_CONTRACT_ON /* only the contraction-invariance check (OCTRACE_OPENCL_CONTRACT) */
#pragma OPENCL FP_CONTRACT ON
#else
#pragma OPENCL FP_CONTRACT OFF
#endif

/* Non-kernel functions: `static` keeps C99 inline semantics from demanding an external
 * definition that no translation unit provides. */
#define oct_device_inline static inline
/* The host's always-inline functions (kernel_compat_host.h). PoCL does not inline every function:
 * it kept the packet walk's eight-wide triangle test out of line, and with it inlined the packet
 * trace took 17-25% less time (docs/decisions.md, OpenCL packets). */
#define oct_device_inline_always static inline __attribute__((always_inline))
/* The host's out-of-line packet walk (kernel_compat_host.h); inlined into OpenCL's packet
 * kernels (entry.cl), as measured. */
#define oct_device_noinline static inline

#define oct_global __global
#define oct_private __private

/* OpenCL C 1.2 has no _Static_assert; an array of negative size fails the build instead. The
 * name becomes part of the typedef, so the build log says which assertion failed. */
#define OCT_STATIC_ASSERT(cond, name) typedef char oct_static_assert_##name[(cond) ? 1 : -1]

#define OCT_INFINITY INFINITY
#define oct_offsetof(T, f) __builtin_offsetof(T, f)

/* float4 is built in and 16-byte aligned, as the host's alignas(16) struct is. */
typedef uint uint32_t;
typedef int int32_t;
typedef ushort uint16_t;
typedef uchar uint8_t;

/* Scalar math. With -cl-fp32-correctly-rounded-divide-sqrt (passed when the device reports
 * CL_FP_CORRECTLY_ROUNDED_DIVIDE_SQRT) sqrt and `/` are correctly rounded as on the host;
 * fma is exact by definition in OpenCL C. */
#define oct_sqrtf(v) sqrt(v)
#define oct_fabsf(v) fabs(v)
#define oct_fmaf(a, b, c) fma((a), (b), (c))
#define oct_powf(a, b) pow((a), (b))
/* The scalar relational builtins return int 1 or 0, the convention the shared code expects. */
#define oct_isfinite(v) isfinite(v)
#define oct_isnan(v) isnan(v)
/* Reinterpreting the bits of a float (next-float rounding of ray origins). */
#define oct_float_as_uint(v) as_uint(v)
#define oct_uint_as_float(v) as_float(v)
#define oct_popcount(v) popcount(v)

#endif
