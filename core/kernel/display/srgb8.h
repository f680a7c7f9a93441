/* The display encoding of one linear colour channel as an 8-bit sRGB value, shared by the host
 * (octrace::to_srgb8, core/src/image_io.cpp: the PNG and the viewer's host upload) and the CUDA
 * display kernel (backends/cuda/kernel/display.cu: the viewer's CUDA-OpenGL interop path), so the
 * two give the same bytes. Not part of the render kernel (kernel.h does not include it).
 *
 * The encoding is a search in the 255 thresholds the host computes once from the sRGB formula
 * (image_io.cpp's srgb8_formula): thresholds[k - 1] is the smallest linear value the formula maps
 * to k or more. A search uses only comparisons, so it is exact on every device, where powf is not
 * (CUDA's powf and glibc's may differ in the last bit, enough to move a rounding boundary).
 * Values outside [0, 1] clamp; NaN and infinities give 0, as the formula's caller does. */
#ifndef OCT_KERNEL_DISPLAY_SRGB8_H
#define OCT_KERNEL_DISPLAY_SRGB8_H

#define OCT_SRGB8_THRESHOLD_COUNT 255u

oct_device_inline uint32_t oct_srgb8_encode(float linear, oct_global const float* thresholds) {
  if (!oct_isfinite(linear)) return 0u;
  /* The answer is the number of thresholds <= linear: binary search in [lo, hi]. */
  uint32_t lo = 0u, hi = OCT_SRGB8_THRESHOLD_COUNT;
  while (lo < hi) {
    const uint32_t mid = (lo + hi + 1u) / 2u;
    if (thresholds[mid - 1u] <= linear)
      lo = mid;
    else
      hi = mid - 1u;
  }
  return lo;
}

#endif
