// The table of compiled TBB kernel variants, generated from the same list as the translation units
// (octrace/kernel_variant_list.inc), so its order is kernel_variants()'s.
#include "tbb_entry.h"

namespace octrace::tbb_kernel {

#define OCT_KERNEL_VARIANT(name, layout, traversal, features, generic) \
  const Variant& variant_##name();
#include "octrace/kernel_variant_list.inc"
#undef OCT_KERNEL_VARIANT

std::span<const Variant> variants() {
  static const Variant table[] = {
#define OCT_KERNEL_VARIANT(name, layout, traversal, features, generic) variant_##name(),
#include "octrace/kernel_variant_list.inc"
#undef OCT_KERNEL_VARIANT
  };
  return table;
}

}  // namespace octrace::tbb_kernel
