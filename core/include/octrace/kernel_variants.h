// Kernel variants (DESIGN.md section 6): a variant is a (layout, traversal, feature mask) key. The
// ahead-of-time list (cmake/octrace_kernel_variants.cmake) is what the TBB and CUDA backends
// compile, in this order; choose_kernel_variant is the one chooser they both use. OpenCL builds
// the scene's exact key at run time and names it with exact_variant_name.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include "octrace/kernel_types.h"

namespace octrace {

struct KernelVariant {
  const char* name;         // "<layout>_<traversal>_<mask name>", e.g. "linear_bfs_tri"
  std::uint32_t layout;     // OCT_LAYOUT_*
  std::uint32_t traversal;  // OCT_TRAVERSAL_*
  std::uint32_t features;   // the bits the variant may use; OCT_FEATURE_ALL when generic
  bool generic;             // reads the scene's mask at run time, so covers every mask
};

// The ahead-of-time list, in the order the backends' tables follow.
std::span<const KernelVariant> kernel_variants();

// Index into kernel_variants() of the variant for the scene: same layout and traversal, the
// covering fixed mask (features & ~mask == 0) with the fewest bits, ties to the first listed; else
// that layout and traversal's generic variant. Throws Error when the list has neither.
std::size_t choose_kernel_variant(const OctSceneInfo& info);

// The name of the exact variant for the scene, as OpenCL builds it:
// "<layout>_<traversal>_<mask in hex>", e.g. "hash_bfs_0x25".
std::string exact_variant_name(const OctSceneInfo& info);

}  // namespace octrace
