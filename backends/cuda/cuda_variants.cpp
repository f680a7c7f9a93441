// The host's table of compiled CUDA kernel variants. It is generated from the same list as the
// entry files (octrace/kernel_variant_list.inc, from cmake/octrace_kernel_variants.cmake), so its
// order is octrace::kernel_variants()'s and the core chooser's index selects from it directly.
#include <iterator>

#include "launch.h"

namespace octrace::cuda_detail {

#define OCT_KERNEL_VARIANT(name, layout, traversal, features, generic)                           \
  int render_##name(const OctKernelGlobals&, const OctFrame&, OctPixel*, LaunchShape);           \
  int trace_##name(const OctKernelGlobals&, const OctRay*, std::uint32_t, OctHit*, LaunchShape); \
  int attributes_##name(KernelAttributes*);
#include "octrace/kernel_variant_list.inc"
#undef OCT_KERNEL_VARIANT

namespace {

const KernelVariantFns kVariants[] = {
#define OCT_KERNEL_VARIANT(name, layout, traversal, features, generic) \
  {render_##name, trace_##name, attributes_##name},
#include "octrace/kernel_variant_list.inc"
#undef OCT_KERNEL_VARIANT
};

}  // namespace

const KernelVariantFns* kernel_variant_fns(std::size_t* count) {
  *count = std::size(kVariants);
  return kVariants;
}

}  // namespace octrace::cuda_detail
