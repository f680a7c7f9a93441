/* What a kernel variant fixes at compile time. A variant is a (layout, traversal, feature mask)
 * key from the one list in cmake/octrace_kernel_variants.cmake; the backend that compiles it
 * defines OCT_LAYOUT_FIXED, OCT_TRAVERSAL_FIXED and OCT_FEATURES_FIXED, and each predicate below
 * becomes a compile-time constant. Left undefined, the predicate is a uniform run-time test of the
 * scene info, which is the generic kernel. Shared code asks only through these three macros. */
#ifndef OCT_KERNEL_BASE_VARIANT_H
#define OCT_KERNEL_BASE_VARIANT_H

#include "kernel/base/feature_bits.h"
#include "kernel/base/ids.h"
#include "kernel/base/shared_types.h"

#ifdef OCT_FEATURES_FIXED
/* A bit outside the variant's mask is a compile-time 0 (its code is dropped); a bit inside it is
 * still the scene's own, so a variant chosen because it covers the scene never turns on an effect
 * the scene's mask leaves off (--features triangles on a lit mesh traces no shadow rays). */
#define OCT_HAS_FEATURE(info, bit) \
  ((((OCT_FEATURES_FIXED) & (bit)) != 0u) && ((((info)->features) & (bit)) != 0u))
#else
#define OCT_HAS_FEATURE(info, bit) ((((info)->features) & (bit)) != 0u)
#endif

#ifdef OCT_LAYOUT_FIXED
#define OCT_LAYOUT_IS(kg, id) ((OCT_LAYOUT_FIXED) == (id))
#else
#define OCT_LAYOUT_IS(kg, id) ((kg)->info.layout == (uint32_t)(id))
#endif

#ifdef OCT_TRAVERSAL_FIXED
#define OCT_TRAVERSAL_IS(kg, id) ((OCT_TRAVERSAL_FIXED) == (id))
#else
#define OCT_TRAVERSAL_IS(kg, id) ((kg)->info.traversal == (uint32_t)(id))
#endif

#endif
