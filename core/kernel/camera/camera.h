/* Primary rays (docs/camera.md). The host computes the basis once per frame; the point (px, py) of
 * the image plane, in pixels from the top-left corner, gets d = normalize(forward + sx right +
 * sy up) with sx = (2 px / W - 1) scale_x and sy = (1 - 2 py / H) scale_y. With one sample per
 * pixel the point is the pixel centre (x + 0.5, y + 0.5); with spp > 1 the samples are stratified
 * jitter: an m x m grid of strata with one random point in each when spp = m^2, else spp strata
 * per axis paired by a per-pixel rotation of a fixed permutation (N-rooks). The random numbers
 * come from an integer hash of (x, y, sample), so every backend draws the same ones. */
#ifndef OCT_KERNEL_CAMERA_CAMERA_H
#define OCT_KERNEL_CAMERA_CAMERA_H

#include "kernel/base/shared_types.h"
#include "kernel/base/vec3.h"

oct_device_inline OctVec3 camera_ray_dir_at(OctFrame frame, float px, float py) {
  float sx = (2.0f * px / (float)frame.width - 1.0f) * frame.scale_x;
  float sy = (1.0f - 2.0f * py / (float)frame.height) * frame.scale_y;
  OctVec3 d = vec3_add(vec3_from_float4(frame.forward),
                       vec3_add(vec3_scale(vec3_from_float4(frame.right), sx),
                                vec3_scale(vec3_from_float4(frame.up), sy)));
  return vec3_normalize(d);
}

/* The ray through the centre of pixel (x, y), y = 0 the top row. */
oct_device_inline OctVec3 camera_ray_dir(OctFrame frame, uint32_t x, uint32_t y) {
  return camera_ray_dir_at(frame, (float)x + 0.5f, (float)y + 0.5f);
}

/* A 32-bit integer mixer (xor-shift-multiply, the "lowbias32" constants of Wellons' hash
 * prospector): consecutive inputs give unrelated outputs. */
oct_device_inline uint32_t oct_hash_u32(uint32_t x) {
  x ^= x >> 16;
  x *= 0x7feb352du;
  x ^= x >> 15;
  x *= 0x846ca68bu;
  x ^= x >> 16;
  return x;
}

/* A float in [0, 1) from the top 24 bits of h, exactly. */
oct_device_inline float oct_hash_unit(uint32_t h) { return (float)(h >> 8) * (1.0f / 16777216.0f); }

/* The direction of sample s (0 <= s < frame.spp) of pixel (x, y). */
oct_device_inline OctVec3 camera_sample_dir(OctFrame frame, uint32_t x, uint32_t y, uint32_t s) {
  if (frame.spp <= 1u) return camera_ray_dir(frame, x, y);
  uint32_t pixel = oct_hash_u32(x * 0x9e3779b9u ^ oct_hash_u32(y ^ 0x632be5abu));
  float u = oct_hash_unit(oct_hash_u32(pixel ^ (2u * s)));
  float v = oct_hash_unit(oct_hash_u32(pixel ^ (2u * s + 1u)));
  uint32_t m = frame.spp_grid;
  uint32_t cx, cy, n;
  if (m * m == frame.spp) {
    cx = s % m;
    cy = s / m;
    n = m;
  } else {
    /* 1031 is a prime above OCT_MAX_SPP, so it is coprime to spp and s -> 1031 s mod spp is a
     * permutation; the per-pixel rotation keeps pixels from sharing one pattern. */
    cx = s;
    cy = (s * 1031u + pixel % frame.spp) % frame.spp;
    n = frame.spp;
  }
  return camera_ray_dir_at(frame, (float)x + ((float)cx + u) / (float)n,
                           (float)y + ((float)cy + v) / (float)n);
}

#endif
