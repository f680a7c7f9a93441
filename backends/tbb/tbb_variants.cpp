// The tables of compiled TBB kernel variants, generated from the same list as the translation units
// (octrace/kernel_variant_list.inc), so their order is kernel_variants()'s: the baseline x86-64
// table, and the x86-64-v3 one, which takes the wider copy of each variant that has one
// (tbb_wide_variants.inc, from backends/tbb/CMakeLists.txt) and the baseline copy of the rest.
#include <cstdlib>
#include <cstring>
#include <string_view>
#if defined(__x86_64__)
#include <cpuid.h>
#endif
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
#if defined(__x86_64__) && defined(__clang__)
  // Clang 14's __builtin_cpu_supports knows neither "x86-64-v3" nor f16c, movbe and lzcnt, so
  // the level is read from CPUID: leaf 1 ECX FMA, MOVBE, POPCNT, OSXSAVE, AVX, F16C; leaf 7 EBX
  // BMI1, AVX2, BMI2; leaf 0x80000001 ECX LZCNT; and XCR0 must show the OS saving SSE and AVX
  // state.
  unsigned a, b, c, d;
  if (!__get_cpuid(1, &a, &b, &c, &d)) return false;
  const unsigned leaf1 =
      (1u << 12) | (1u << 22) | (1u << 23) | (1u << 27) | (1u << 28) | (1u << 29);
  if ((c & leaf1) != leaf1) return false;
  unsigned xcr0_lo, xcr0_hi;
  __asm__("xgetbv" : "=a"(xcr0_lo), "=d"(xcr0_hi) : "c"(0));
  if ((xcr0_lo & 6u) != 6u) return false;
  if (!__get_cpuid_count(7, 0, &a, &b, &c, &d)) return false;
  const unsigned leaf7 = (1u << 3) | (1u << 5) | (1u << 8);
  if ((b & leaf7) != leaf7) return false;
  if (!__get_cpuid(0x80000001u, &a, &b, &c, &d)) return false;
  return (c & (1u << 5)) != 0;
#elif defined(__x86_64__) && defined(__GNUC__)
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
