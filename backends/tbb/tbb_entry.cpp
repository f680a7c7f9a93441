// The TBB entry file: compat + globals + the shared kernel, wrapped in tbb::parallel_for over image
// tiles (8x8 by default, the thesis's Annex C block). Compiled once per variant of
// cmake/octrace_kernel_variants.cmake, with OCT_TBB_VARIANT, OCT_LAYOUT_FIXED, OCT_TRAVERSAL_FIXED
// and (except for a generic mask) OCT_FEATURES_FIXED defined by CMake.
#include "kernel/compat.h"
#include "kernel/globals.h"

namespace octrace {
// clang-format off
#include "kernel/kernel.h"
// clang-format on
}  // namespace octrace

#include <tbb/blocked_range.h>
#include <tbb/blocked_range2d.h>
#include <tbb/parallel_for.h>

#include "tbb_entry.h"

#ifndef OCT_TBB_VARIANT
#error "OCT_TBB_VARIANT must name the variant"
#endif
#define OCT_TBB_CAT2(a, b) a##b
#define OCT_TBB_CAT(a, b) OCT_TBB_CAT2(a, b)

namespace octrace::tbb_kernel {
namespace {

// Packets pay where the lane loops are vectorized with fused multiply-adds (Packets in
// tbb_entry.h).
#if defined(__AVX2__) && defined(__FMA__)
constexpr bool kPacketsPay = true;
#else
constexpr bool kPacketsPay = false;
#endif

bool packets_for(int mode) { return mode == kPacketsOn || (mode == kPacketsAuto && kPacketsPay); }

void render(const OctKernelGlobals& kg, const OctFrame& frame, OctPixel* out, unsigned tile_w,
            unsigned tile_h, int mode) {
  const bool packets = packets_for(mode);
  tbb::parallel_for(
      tbb::blocked_range2d<std::uint32_t>(0, frame.row_count, tile_h, 0, frame.width, tile_w),
      [&](const tbb::blocked_range2d<std::uint32_t>& r) {
        for (std::uint32_t y = r.rows().begin(); y != r.rows().end(); ++y) {
          if (!packets) {
            for (std::uint32_t x = r.cols().begin(); x != r.cols().end(); ++x)
              entry_render_pixel(&kg, frame, x, y, out);
            continue;
          }
          // The tile's row in packets of OCT_PACKET_LANES pixels (the last one may be shorter).
          for (std::uint32_t x = r.cols().begin(); x < r.cols().end(); x += OCT_PACKET_LANES)
            entry_render_packet(&kg, frame, x, y, r.cols().end() - x, out);
        }
      });
}

void trace(const OctKernelGlobals& kg, const OctRay* rays, std::uint32_t count, OctHit* out,
           int mode) {
  if (!packets_for(mode)) {
    tbb::parallel_for(tbb::blocked_range<std::uint32_t>(0, count, 64),
                      [&](const tbb::blocked_range<std::uint32_t>& r) {
                        for (std::uint32_t i = r.begin(); i != r.end(); ++i)
                          entry_trace_ray(&kg, rays, i, out);
                      });
    return;
  }
  // Packets of OCT_PACKET_LANES consecutive rays, 8 packets per task at least.
  const std::uint32_t packets_total = (count + OCT_PACKET_LANES - 1u) / OCT_PACKET_LANES;
  tbb::parallel_for(tbb::blocked_range<std::uint32_t>(0, packets_total, 8),
                    [&](const tbb::blocked_range<std::uint32_t>& r) {
                      for (std::uint32_t p = r.begin(); p != r.end(); ++p) {
                        const std::uint32_t first = p * OCT_PACKET_LANES;
                        entry_trace_packet(&kg, rays, first, count - first, out);
                      }
                    });
}

void probe(std::uint32_t* out) { entry_probe(out); }

}  // namespace

const Variant& OCT_TBB_CAT(variant_, OCT_TBB_VARIANT)() {
  static const Variant v{render, trace, probe};
  return v;
}

}  // namespace octrace::tbb_kernel
