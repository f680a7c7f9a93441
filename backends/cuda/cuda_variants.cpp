// The host's table of compiled CUDA kernel variants and the choice among them (DESIGN.md section 6).
// The list comes from backends/cuda/CMakeLists.txt (cuda_variant_list.inc), the same lists that
// generate the entry files, so a variant cannot be declared here and missing there.
#include <iterator>

#include "launch.h"
#include "octrace/kernel_types.h"

namespace octrace::cuda_detail {

#define OCT_CUDA_VARIANT(name, layout, features, generic) \
  int render_##name(const RenderArgs&);                   \
  int trace_##name(const TraceArgs&);                     \
  int attributes_##name(KernelAttributes*);
#include "cuda_variant_list.inc"
#undef OCT_CUDA_VARIANT

namespace {

const KernelVariant kVariants[] = {
#define OCT_CUDA_VARIANT(name, layout, features, generic) \
  {#name, layout, features, generic != 0, render_##name, trace_##name, attributes_##name},
#include "cuda_variant_list.inc"
#undef OCT_CUDA_VARIANT
};

int bit_count(std::uint32_t v) {
  int n = 0;
  for (; v != 0u; v &= v - 1u) ++n;
  return n;
}

}  // namespace

const KernelVariant* kernel_variants(std::size_t* count) {
  *count = std::size(kVariants);
  return kVariants;
}

const KernelVariant* choose_variant(std::uint32_t layout, std::uint32_t features) {
  const KernelVariant* best = nullptr;
  const KernelVariant* generic = nullptr;
  for (const KernelVariant& v : kVariants) {
    if (v.layout != layout) continue;
    if (v.generic) {
      if (generic == nullptr) generic = &v;
      continue;
    }
    if ((features & ~v.features) != 0u) continue;
    // Fewest bits wins; ties go to the first listed, so the choice is deterministic.
    if (best == nullptr || bit_count(v.features) < bit_count(best->features)) best = &v;
  }
  return best != nullptr ? best : generic;
}

}  // namespace octrace::cuda_detail
