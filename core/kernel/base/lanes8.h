/* Eight-wide loops over lanes (a packet's rays, octree/traverse_packet.h, or a block of a leaf's
 * triangles, octree/sparse/corners.h) and the bit mask that sums up what they found. */
#ifndef OCT_KERNEL_BASE_LANES8_H
#define OCT_KERNEL_BASE_LANES8_H

/* One AVX2 register of floats. */
#define OCT_LANES8 8

/* Bit l set where flag[l] is negative, of eight lane flags (each 0 or -1) that a loop over the
 * lanes wrote: every lane mask of the eight-wide loops is made this way. A backend's compat header
 * may define a faster one and OCT_HAVE_LANE_BITS8 (the host's is one movemask on AVX2). */
#ifndef OCT_HAVE_LANE_BITS8
oct_device_inline uint32_t oct_lane_bits8(oct_private const int32_t* flag) {
  uint32_t bits = 0u;
  for (int l = 0; l < OCT_LANES8; ++l) bits |= flag[l] < 0 ? (1u << l) : 0u;
  return bits;
}
#endif

#endif
