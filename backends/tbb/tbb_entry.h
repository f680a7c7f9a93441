// Entry points of one compiled TBB kernel variant (tbb_entry.cpp is compiled once per feature
// mask; OCT_TBB_VARIANT names the copy).
#pragma once

#include <cstdint>

#include "octrace/kernel_types.h"
// clang-format off
#include "kernel/kernel_globals.h"
// clang-format on

namespace octrace::tbb_kernel {

struct Variant {
  const char* name;
  std::uint32_t features;  // OCT_FEATURE_ALL for the generic variant
  void (*render)(const OctKernelGlobals& kg, const OctFrame& frame, OctPixel* out,
                 unsigned tile_w, unsigned tile_h);
  void (*trace)(const OctKernelGlobals& kg, const OctRay* rays, std::uint32_t count, OctHit* out);
  void (*probe)(std::uint32_t* out);
};

#define OCT_TBB_DECLARE_VARIANT(suffix) const Variant& variant_##suffix();
OCT_TBB_DECLARE_VARIANT(generic)
OCT_TBB_DECLARE_VARIANT(triangles)
OCT_TBB_DECLARE_VARIANT(spheres)
#undef OCT_TBB_DECLARE_VARIANT

}  // namespace octrace::tbb_kernel
