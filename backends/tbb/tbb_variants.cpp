// The tables of compiled TBB kernel variants, generated from the same list as the translation units
// (octrace/kernel_variant_list.inc), so their order is kernel_variants()'s: the baseline x86-64
// table, and the x86-64-v3 one, which takes the wider copy of each variant that has one
// (tbb_wide_variants.inc, from backends/tbb/CMakeLists.txt) and the baseline copy of the rest.
#include <cstdlib>
#include <cstring>
#include <string_view>
#include <vector>

#include "octrace/kernel_variants.h"
#include "tbb_entry.h"

namespace octrace::tbb_kernel {

#define OCT_KERNEL_VARIANT(name, layout, traversal, features, generic) \
  const Variant& variant_##name();
#include "octrace/kernel_variant_list.inc"
#undef OCT_KERNEL_VARIANT

#define OCT_TBB_WIDE(name) const Variant& variant_##name##_v3();
#include "tbb_wide_variants.inc"
#undef OCT_TBB_WIDE

namespace {

std::span<const Variant> baseline_table() {
  static const Variant table[] = {
#define OCT_KERNEL_VARIANT(name, layout, traversal, features, generic) variant_##name(),
#include "octrace/kernel_variant_list.inc"
#undef OCT_KERNEL_VARIANT
  };
  return table;
}

struct WideCopy {
  const char* name;
  const Variant& (*get)();
};

std::span<const Variant> wide_table() {
  static const std::vector<Variant> table = [] {
    const auto base = baseline_table();
    std::vector<Variant> t(base.begin(), base.end());
    const WideCopy wide[] = {
#define OCT_TBB_WIDE(name) {#name, variant_##name##_v3},
#include "tbb_wide_variants.inc"
#undef OCT_TBB_WIDE
        {nullptr, nullptr}};
    const auto names = kernel_variants();
    for (const WideCopy& w : wide)
      for (std::size_t i = 0; w.name && i < names.size(); ++i)
        if (std::string_view(names[i].name) == w.name) t[i] = w.get();
    return t;
  }();
  return table;
}

bool cpu_has_v3() {
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
  __builtin_cpu_init();
  return __builtin_cpu_supports("x86-64-v3");
#else
  return false;
#endif
}

}  // namespace

bool wide_isa_compiled() {
  const WideCopy wide[] = {
#define OCT_TBB_WIDE(name) {#name, variant_##name##_v3},
#include "tbb_wide_variants.inc"
#undef OCT_TBB_WIDE
      {nullptr, nullptr}};
  return wide[0].name != nullptr;
}

const char* isa_name() {
  const char* force = std::getenv("OCTRACE_TBB_ISA");
  if (force && std::strcmp(force, "baseline") == 0) return "x86-64";
  return wide_isa_compiled() && cpu_has_v3() ? "x86-64-v3" : "x86-64";
}

std::span<const Variant> variants() {
  return std::strcmp(isa_name(), "x86-64-v3") == 0 ? wide_table() : baseline_table();
}

}  // namespace octrace::tbb_kernel
