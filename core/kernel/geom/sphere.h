/* Ray-sphere test after Haines, Guenther and Akenine-Moeller, Ray Tracing Gems ch. 7: the
 * discriminant is formed from the perpendicular distance of the centre to the ray, which does not
 * cancel for small distant spheres, and the near root comes from the stable q form, which does not
 * cancel when the origin is close to the surface.
 *
 * Returns the smallest root in (tmin, tmax) or a negative value for a miss. */
#ifndef OCT_KERNEL_GEOM_SPHERE_H
#define OCT_KERNEL_GEOM_SPHERE_H

#include "kernel/base/vec3.h"
#include "kernel/geom/ray.h"

/* sphere_intersect from the ray's components (origin o, direction d, range tmin..tmax). `mode`, a
 * constant: OCT_SPHERE_EARLY_EXIT returns -1 at once when the ray's line misses the sphere;
 * OCT_SPHERE_LINE_ONLY returns 0 when it meets it and -1 when not, without the roots;
 * OCT_SPHERE_FULL computes every value and chooses the answer at the end, so that a loop over a
 * packet's lanes (octree/traverse_packet.h) has no branch and gets the values the one-ray test
 * gets. */
#define OCT_SPHERE_FULL 0
#define OCT_SPHERE_EARLY_EXIT 1
#define OCT_SPHERE_LINE_ONLY 2
oct_device_inline_always float sphere_intersect_parts(float ox, float oy, float oz, float dx,
                                                      float dy, float dz, float tmin, float tmax,
                                                      float4 sphere, int mode) {
  OctVec3 dir = vec3_make(dx, dy, dz);
  OctVec3 f = vec3_sub(vec3_make(ox, oy, oz), vec3_from_float4(sphere));
  float r = sphere.w;
  float a = vec3_dot(dir, dir);
  float beta = -vec3_dot(f, dir);
  OctVec3 l = vec3_add(f, vec3_scale(dir, beta / a));
  float disc = a * (r * r - vec3_dot(l, l));
  int meets = disc >= 0.0f;
  if (mode == OCT_SPHERE_LINE_ONLY) return meets ? 0.0f : -1.0f;
  if (mode == OCT_SPHERE_EARLY_EXIT && !meets) return -1.0f;
  float c = vec3_dot(f, f) - r * r;
  float sq = oct_sqrtf(meets ? disc : 0.0f);
  float q = beta + (beta < 0.0f ? -sq : sq);
  float t0 = q == 0.0f ? 0.0f : c / q;
  float t1 = q == 0.0f ? 0.0f : q / a;
  float lo = t0 > t1 ? t1 : t0, hi = t0 > t1 ? t0 : t1;
  float t = (hi > tmin && hi < tmax) ? hi : -1.0f;
  t = (lo > tmin && lo < tmax) ? lo : t;
  return meets ? t : -1.0f;
}

oct_device_inline float sphere_intersect(oct_private const OctRayState* ray, float4 sphere) {
  return sphere_intersect_parts(ray->org.x, ray->org.y, ray->org.z, ray->dir.x, ray->dir.y,
                                ray->dir.z, ray->tmin, ray->tmax, sphere, OCT_SPHERE_EARLY_EXIT);
}

/* The textbook quadratic of --sphere quadratic: b^2 - 4ac cancels for a
 * small distant sphere (false hits and misses), and -b + sqrt(disc) cancels for an origin near the
 * surface. Kept for the accuracy study; same contract as sphere_intersect. */
oct_device_inline float sphere_intersect_quadratic(oct_private const OctRayState* ray,
                                                   float4 sphere) {
  OctVec3 f = vec3_sub(ray->org, vec3_from_float4(sphere));
  float a = vec3_dot(ray->dir, ray->dir);
  float b = 2.0f * vec3_dot(f, ray->dir);
  float c = vec3_dot(f, f) - sphere.w * sphere.w;
  float disc = b * b - 4.0f * a * c;
  if (!(disc >= 0.0f)) return -1.0f;
  float sq = oct_sqrtf(disc);
  float t0 = (-b - sq) / (2.0f * a), t1 = (-b + sq) / (2.0f * a);
  if (t0 > ray->tmin && t0 < ray->tmax) return t0;
  if (t1 > ray->tmin && t1 < ray->tmax) return t1;
  return -1.0f;
}

#endif
