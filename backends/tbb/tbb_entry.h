// Entry points of one compiled TBB kernel variant (tbb_entry.cpp is compiled once per entry of the
// variant list; OCT_TBB_VARIANT names the copy) and the table of all of them, in the order of
// octrace::kernel_variants().
#pragma once

#include <cstdint>
#include <span>

#include "octrace/kernel_types.h"

namespace octrace::tbb_kernel {

// Whether a call walks the tree in packets of eight rays (core/kernel/octree/traverse_packet.h):
// Auto where the copy was compiled with AVX2 and FMA (the x86-64-v3 copies, whose lane loops are
// vectorized; the baseline copies would call libm's fmaf per lane, and their packets were 1.7x
// slower than one ray at a time), On and Off always (OCTRACE_TBB_PACKETS=on / off).
enum Packets : int { kPacketsOff = 0, kPacketsOn = 1, kPacketsAuto = 2 };

struct Variant {
  // packets (a Packets value): each tile row's primary rays walk the tree eight at a time
  // (entry_render_packet), or one by one (entry_render_pixel); the same pixels either way, bit for
  // bit.
  void (*render)(const OctKernelGlobals& kg, const OctFrame& frame, OctPixel* out, unsigned tile_w,
                 unsigned tile_h, int packets);
  // packets (a Packets value): consecutive rays walk the tree eight at a time
  // (entry_trace_packet), or one by one (entry_trace_ray); the same records either way, bit for
  // bit.
  void (*trace)(const OctKernelGlobals& kg, const OctRay* rays, std::uint32_t count, OctHit* out,
                int packets);
  void (*probe)(std::uint32_t* out);
};

// One entry per octrace::kernel_variants() entry, same order (tbb_variants.cpp), for the
// instruction set isa_name() names: "x86-64-v3" where this CPU has it, some variants were compiled
// for it and OCTRACE_TBB_ISA is not "baseline"; else "x86-64". Read at each call, so a scene
// uploaded after the environment changes gets the other table.
std::span<const Variant> variants();
const char* isa_name();
// Whether any variant was compiled a second time for x86-64-v3 (OCTRACE_TBB_WIDE_ISA).
bool wide_isa_compiled();

}  // namespace octrace::tbb_kernel
