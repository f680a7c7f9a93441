#include "octrace/kernel_variants.h"

#include <fmt/format.h>

#include <bit>
#include <iterator>

#include "octrace/error.h"
#include "octrace/octree_layout.h"

namespace octrace {

namespace {

constexpr KernelVariant kVariants[] = {
#define OCT_KERNEL_VARIANT(name, layout, traversal, features, generic) \
  {#name, layout, traversal, features, generic != 0},
#include "octrace/kernel_variant_list.inc"
#undef OCT_KERNEL_VARIANT
};

}  // namespace

std::span<const KernelVariant> kernel_variants() { return kVariants; }

std::size_t choose_kernel_variant(const OctSceneInfo& info) {
  std::size_t best = std::size(kVariants), generic = std::size(kVariants);
  for (std::size_t i = 0; i < std::size(kVariants); ++i) {
    const KernelVariant& v = kVariants[i];
    // The exhaustive layout has no tree: its variants serve every traversal.
    if (v.layout != info.layout ||
        (v.traversal != info.traversal && info.layout != OCT_LAYOUT_EXHAUSTIVE))
      continue;
    if (v.generic) {
      if (generic == std::size(kVariants)) generic = i;
      continue;
    }
    if ((info.features & ~v.features) != 0u) continue;
    if (best == std::size(kVariants) ||
        std::popcount(v.features) < std::popcount(kVariants[best].features))
      best = i;
  }
  if (best != std::size(kVariants)) return best;
  if (generic != std::size(kVariants)) return generic;
  throw Error(
      fmt::format("no compiled kernel variant for layout {} and traversal {} "
                  "(cmake/octrace_kernel_variants.cmake lists none)",
                  info.layout, info.traversal));
}

std::string exact_variant_name(const OctSceneInfo& info) {
  const char* layout =
      info.layout < OCT_LAYOUT_COUNT ? layout_name(static_cast<Layout>(info.layout)) : "unknown";
  const char* traversal = info.traversal < OCT_TRAVERSAL_COUNT
                              ? traversal_name(static_cast<Traversal>(info.traversal))
                              : "unknown";
  return fmt::format("{}_{}_0x{:x}", layout, traversal, info.features);
}

}  // namespace octrace
