/* The private ray record and its per-ray precomputation: reciprocal direction for the slab test
 * and the axis permutation and shear of the watertight triangle test (Woop, Benthin, Wald 2013). */
#ifndef OCT_KERNEL_GEOM_RAY_H
#define OCT_KERNEL_GEOM_RAY_H

#include "kernel/base/vec3.h"

typedef struct OctRayState {
  OctVec3 org;
  OctVec3 dir;
  OctVec3 inv_dir;
  float tmin;
  float tmax;
  int kx;
  int ky;
  int kz;
  float sx;
  float sy;
  float sz;
  float far_scale; /* slab far-distance widening (geom/box.h): 1 + 2 gamma3, or 1 for --box plain */
} OctRayState;

oct_device_inline OctRayState ray_setup(OctVec3 org, OctVec3 dir, float tmin, float tmax) {
  OctRayState r;
  r.org = org;
  r.dir = dir;
  /* 1/±0 = ±inf is wanted here: the slab test handles infinities and keeps the sign of -0. */
  r.inv_dir = vec3_make(1.0f / dir.x, 1.0f / dir.y, 1.0f / dir.z);
  r.tmin = tmin;
  r.tmax = tmax;
  float ax = oct_fabsf(dir.x), ay = oct_fabsf(dir.y), az = oct_fabsf(dir.z);
  int kz = (ax > ay) ? (ax > az ? 0 : 2) : (ay > az ? 1 : 2);
  int kx = kz + 1 == 3 ? 0 : kz + 1;
  int ky = kx + 1 == 3 ? 0 : kx + 1;
  float dz = vec3_get(dir, kz);
  if (dz < 0.0f) {
    int tmp = kx;
    kx = ky;
    ky = tmp;
  }
  r.kx = kx;
  r.ky = ky;
  r.kz = kz;
  r.sx = vec3_get(dir, kx) / dz;
  r.sy = vec3_get(dir, ky) / dz;
  r.sz = 1.0f / dz;
  r.far_scale = 1.0f + 2.0f * OCT_GAMMA3;
  return r;
}

/* A ray with a NaN or infinite component, a zero direction or an empty t range can hit nothing;
 * rejecting it up front keeps it from walking the whole tree. */
/* One expression without early exits, so that a loop over a packet's lanes (traverse_packet.h)
 * stays a plain loop; a NaN tmax fails tmin <= tmax. */
oct_device_inline int ray_is_valid(OctVec3 org, OctVec3 dir, float tmin, float tmax) {
  float s = org.x + org.y + org.z + dir.x + dir.y + dir.z;
  int finite = (oct_isfinite(s) != 0) & (oct_isfinite(tmin) != 0);
  int range = tmin <= tmax;
  int nonzero = (dir.x != 0.0f) | (dir.y != 0.0f) | (dir.z != 0.0f);
  return finite & range & nonzero;
}

#endif
