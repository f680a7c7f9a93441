/* Watertight ray-triangle test (Woop, Benthin, Wald, JCGT 2(1), 2013). Edge functions depend only
 * on the edge's two vertices after the per-ray shear, and are computed as differences of products
 * (Kahan), so neighbouring triangles agree on the sign along a shared edge whether or not the
 * compiler fuses multiply-adds: no cracks and no leaks between them.
 *
 * Degenerate (zero-area) triangles have det == 0 and are never hit. */
#ifndef OCT_KERNEL_GEOM_TRIANGLE_H
#define OCT_KERNEL_GEOM_TRIANGLE_H

#include "kernel/base/lanes8.h"
#include "kernel/base/vec3.h"
#include "kernel/geom/ray.h"

/* The sheared edge functions u, v, w (the scaled barycentrics of p0, p1, p2), the scaled distance
 * t * det, and a bound on the rounding error of t * det (pbrt-v4 section 6.8.7, scaled by det) so
 * that a hit too close to the origin to be told from t = 0 can be refused, from the corners
 * relative to the ray's origin and already permuted to its axes (a = p0 - org, (ax_, ay_, az) its
 * kx, ky, kz components; likewise b, c). Returns 0 when the ray misses the triangle's interior
 * and edges. `mode`, a constant: OCT_TRI_EARLY_EXIT returns as soon as that is known;
 * OCT_TRI_EDGES_ONLY returns the answer without computing t_scaled and its bound; OCT_TRI_FULL
 * computes every output all the same, so that a loop over a packet's lanes
 * (octree/traverse_packet.h) has no branch and gets the very values the one-ray test gets.
 * sx, sy, sz: the ray's shear (geom/ray.h). */
#define OCT_TRI_FULL 0
#define OCT_TRI_EARLY_EXIT 1
#define OCT_TRI_EDGES_ONLY 2
oct_device_inline_always int triangle_edges_sheared(
    float sx, float sy, float sz, float ax_, float ay_, float az, float bx_, float by_, float bz,
    float cx_, float cy_, float cz, int mode, oct_private float* u, oct_private float* v,
    oct_private float* w, oct_private float* t_scaled, oct_private float* t_scaled_err) {
  /* The shear is one explicit fused multiply-add per coordinate. Written as x - s*z, a compiler
   * that contracts (GCC -ffp-contract=fast, OpenCL FP_CONTRACT ON, nvcc --fmad=true) fuses it in
   * some inlined copies and not in others, so a vertex's sheared coordinates could differ between
   * the triangles that share it, and 3.6% of rays at shared edges fell through (numerics.md case 3;
   * docs/accuracy.md). */
  float ax = oct_fmaf(-sx, az, ax_);
  float ay = oct_fmaf(-sy, az, ay_);
  float bx = oct_fmaf(-sx, bz, bx_);
  float by = oct_fmaf(-sy, bz, by_);
  float cx = oct_fmaf(-sx, cz, cx_);
  float cy = oct_fmaf(-sy, cz, cy_);
  *u = oct_difference_of_products(cx, by, cy, bx);
  *v = oct_difference_of_products(ax, cy, ay, cx);
  *w = oct_difference_of_products(bx, ay, by, ax);
#ifdef OCT_TEST_LEAKY_EDGES /* test hook (test_conformance_mutation.cpp): strict, leaky edges */
  int inside =
      !((*u <= 0.0f || *v <= 0.0f || *w <= 0.0f) && (*u >= 0.0f || *v >= 0.0f || *w >= 0.0f));
#else
  /* Mixed signs miss: some edge function below zero and some above. Tested as min < 0 and max > 0,
   * one branch instead of the chain of up to six that (u < 0 || v < 0 || w < 0) && (u > 0 || ...)
   * compiles to, whose outcomes change from triangle to triangle. A NaN edge function (an
   * overflow) may pass here, but it makes t NaN, which triangle_t refuses. */
  float lo = oct_fminf(oct_fminf(*u, *v), *w), hi = oct_fmaxf(oct_fmaxf(*u, *v), *w);
  int inside = !((lo < 0.0f) & (hi > 0.0f));
#endif
  if ((mode == OCT_TRI_EARLY_EXIT && !inside) || mode == OCT_TRI_EDGES_ONLY) return inside;
  float zs0 = sz * az, zs1 = sz * bz, zs2 = sz * cz;
  *t_scaled = *u * zs0 + *v * zs1 + *w * zs2;
  /* Error bound of t_scaled from the errors of the sheared coordinates and edge functions. The
   * sheared x and y are lengths; the scaled depths zs = z / dir_z are in units of the ray's t. The
   * shear's error (ax - sx az, |sx| <= 1) is a length, so delta_x takes the unscaled depth max_z,
   * not max_zt as pbrt-v4 writes it: with max_zt a ray whose direction is far from unit length (a
   * shadow ray to a light 3e-5 away in a scene scaled by 1e-4) got a bound 2e4 times too large
   * and lost its occluder, and one 1e3 long got a bound too small (numerics.md case 19,
   * docs/accuracy.md). */
  float max_zt = oct_fmaxf(oct_fmaxf(oct_fabsf(zs0), oct_fabsf(zs1)), oct_fabsf(zs2));
  float max_z = oct_fmaxf(oct_fmaxf(oct_fabsf(az), oct_fabsf(bz)), oct_fabsf(cz));
  float max_xt = oct_fmaxf(oct_fmaxf(oct_fabsf(ax), oct_fabsf(bx)), oct_fabsf(cx));
  float max_yt = oct_fmaxf(oct_fmaxf(oct_fabsf(ay), oct_fabsf(by)), oct_fabsf(cy));
  float max_e = oct_fmaxf(oct_fmaxf(oct_fabsf(*u), oct_fabsf(*v)), oct_fabsf(*w));
  float delta_z = OCT_GAMMA3 * max_zt;
  float delta_x = OCT_GAMMA5 * (max_xt + max_z);
  float delta_y = OCT_GAMMA5 * (max_yt + max_z);
  float delta_e = 2.0f * (OCT_GAMMA2 * max_xt * max_yt + delta_y * max_xt + delta_x * max_yt);
  float err = 3.0f * (OCT_GAMMA3 * max_e * max_zt + delta_e * max_zt + delta_z * max_e);
  /* With every corner ahead of the origin by more than its depth's own rounding, t is a convex
   * combination of the corners' depths (u, v, w share a sign), so it is positive whatever the
   * errors of the edge functions: the bound only matters for a triangle that reaches back to the
   * origin, as the one a secondary ray leaves does. Without this, a needle (aspect 1e7) seen from
   * afar is refused, its edge functions' bound exceeding their values. Such a bound is handed
   * back negated, which triangle_t reads as 0: err stays used on both sides of the choice, so
   * that a compiler keeping IEEE traps (GCC's default -ftrapping-math) does not move its
   * arithmetic under a branch, which would keep the packet's lane loop from being vectorized. */
  float min_zt = oct_fminf(oct_fminf(zs0, zs1), zs2);
  *t_scaled_err = min_zt > delta_z ? -err : err;
  return inside;
}

/* triangle_edges_sheared of the ray against corners p0, p1, p2, with the early exit. */
oct_device_inline int triangle_edges(oct_private const OctRayState* ray, OctVec3 p0, OctVec3 p1,
                                     OctVec3 p2, oct_private float* u, oct_private float* v,
                                     oct_private float* w, oct_private float* t_scaled,
                                     oct_private float* t_scaled_err) {
  OctVec3 a = vec3_sub(p0, ray->org);
  OctVec3 b = vec3_sub(p1, ray->org);
  OctVec3 c = vec3_sub(p2, ray->org);
  return triangle_edges_sheared(ray->sx, ray->sy, ray->sz, vec3_get(a, ray->kx),
                                vec3_get(a, ray->ky), vec3_get(a, ray->kz), vec3_get(b, ray->kx),
                                vec3_get(b, ray->ky), vec3_get(b, ray->kz), vec3_get(c, ray->kx),
                                vec3_get(c, ray->ky), vec3_get(c, ray->kz), OCT_TRI_EARLY_EXIT, u,
                                v, w, t_scaled, t_scaled_err);
}

/* The distance t = t_scaled / det in (tmin, tmax), or -1 for a miss, without a branch. A t that
 * does not exceed its own error bound is a miss too: a secondary ray leaving this surface from an
 * error-bounded origin (geom/surface.h) must not find it again at t ~ 0. A negative bound (one
 * triangle_edges_sheared found not to apply) counts as 0. */
oct_device_inline float triangle_t(float tmin, float tmax, float u, float v, float w,
                                   float t_scaled, float t_scaled_err) {
  float det = u + v + w;
  float t = t_scaled / det;
  float bound = t_scaled_err >= 0.0f ? t_scaled_err : 0.0f;
  int hit = (det != 0.0f) & (t > tmin) & (t < tmax) & !(t <= bound / oct_fabsf(det));
  return hit ? t : -1.0f;
}

/* triangle_intersect for eight (ray, triangle) pairs at once, in eight-wide loops: pair j's
 * corners relative to its ray's origin and permuted to its ray's axes in r[corner][axis][j], its
 * ray's shear and range in sx[j] .. tmax[j]. The edge functions of all eight first
 * (OCT_TRI_EDGES_ONLY), and only when some pair of `mask` is inside its edges the whole test again
 * without its early exit, then triangle_t: the one-ray test's values, bit for bit. Most pairs miss,
 * and then the distance, its bound and both divisions are skipped. r is read only. Fills t[j]
 * (negative for a miss) and returns the pairs of `mask` hit. The packet walk's two forms use it:
 * one triangle against eight rays (octree/traverse_packet.h) and eight triangles of a leaf against
 * one ray (octree/sparse/corners.h). */
oct_device_inline_always uint32_t triangle_test8(
    oct_private float (*r)[3][OCT_LANES8], oct_private const float* sx, oct_private const float* sy,
    oct_private const float* sz, oct_private const float* tmin, oct_private const float* tmax,
    uint32_t mask, oct_private float* t) {
  int32_t flag[OCT_LANES8];
  for (int j = 0; j < OCT_LANES8; ++j) {
    float u, v, w, ts, te;
    int in = triangle_edges_sheared(sx[j], sy[j], sz[j], r[0][0][j], r[0][1][j], r[0][2][j],
                                    r[1][0][j], r[1][1][j], r[1][2][j], r[2][0][j], r[2][1][j],
                                    r[2][2][j], OCT_TRI_EDGES_ONLY, &u, &v, &w, &ts, &te);
    flag[j] = in ? -1 : 0;
    t[j] = -1.0f;
  }
  if ((oct_lane_bits8(flag) & mask) == 0u) return 0u;
  for (int j = 0; j < OCT_LANES8; ++j) {
    float u, v, w, ts, te;
    int in = triangle_edges_sheared(sx[j], sy[j], sz[j], r[0][0][j], r[0][1][j], r[0][2][j],
                                    r[1][0][j], r[1][1][j], r[1][2][j], r[2][0][j], r[2][1][j],
                                    r[2][2][j], OCT_TRI_FULL, &u, &v, &w, &ts, &te);
    float tl = triangle_t(tmin[j], tmax[j], u, v, w, ts, te);
    t[j] = in ? tl : -1.0f;
    flag[j] = t[j] >= 0.0f ? -1 : 0;
  }
  return oct_lane_bits8(flag) & mask;
}

/* The distance t in (tmin, tmax), or a negative value for a miss. */
oct_device_inline float triangle_intersect(oct_private const OctRayState* ray, OctVec3 p0,
                                           OctVec3 p1, OctVec3 p2) {
  float u, v, w, t_scaled, t_scaled_err;
  if (!triangle_edges(ray, p0, p1, p2, &u, &v, &w, &t_scaled, &t_scaled_err)) return -1.0f;
  return triangle_t(ray->tmin, ray->tmax, u, v, w, t_scaled, t_scaled_err);
}

/* Barycentric coordinates (b0, b1, b2) of the ray's crossing of the triangle's plane, from the
 * same edge functions the hit was found with; (1/3, 1/3, 1/3) if the ray no longer meets it. */
oct_device_inline OctVec3 triangle_barycentrics(oct_private const OctRayState* ray, OctVec3 p0,
                                                OctVec3 p1, OctVec3 p2) {
  float u, v, w, t_scaled, t_scaled_err;
  if (!triangle_edges(ray, p0, p1, p2, &u, &v, &w, &t_scaled, &t_scaled_err) || u + v + w == 0.0f)
    return vec3_make(1.0f / 3.0f, 1.0f / 3.0f, 1.0f / 3.0f);
  float inv = 1.0f / (u + v + w);
  return vec3_make(u * inv, v * inv, w * inv);
}

/* Moller-Trumbore (JGT 2(1), 1997) in float: the textbook test of --triangle mt, kept so that the
 * accuracy study can show what watertightness costs. Its edge tests use barycentrics that each
 * triangle rounds on its own, so a ray through a shared edge can miss both neighbours (a crack),
 * and it has no t error bound, so a secondary ray may find its own surface again. On a hit,
 * *b1 and *b2 are the barycentrics of p1 and p2. */
oct_device_inline float triangle_intersect_mt_uv(oct_private const OctRayState* ray, OctVec3 p0,
                                                 OctVec3 p1, OctVec3 p2, oct_private float* b1,
                                                 oct_private float* b2) {
  OctVec3 e1 = vec3_sub(p1, p0);
  OctVec3 e2 = vec3_sub(p2, p0);
  OctVec3 pv = vec3_cross(ray->dir, e2);
  float det = vec3_dot(e1, pv);
  if (det == 0.0f) return -1.0f;
  float inv = 1.0f / det;
  OctVec3 s = vec3_sub(ray->org, p0);
  float u = vec3_dot(s, pv) * inv;
  if (u < 0.0f || u > 1.0f) return -1.0f;
  OctVec3 q = vec3_cross(s, e1);
  float v = vec3_dot(ray->dir, q) * inv;
  if (v < 0.0f || u + v > 1.0f) return -1.0f;
  float t = vec3_dot(e2, q) * inv;
  if (!(t > ray->tmin && t < ray->tmax)) return -1.0f;
  *b1 = u;
  *b2 = v;
  return t;
}

oct_device_inline float triangle_intersect_mt(oct_private const OctRayState* ray, OctVec3 p0,
                                              OctVec3 p1, OctVec3 p2) {
  float b1, b2;
  return triangle_intersect_mt_uv(ray, p0, p1, p2, &b1, &b2);
}

/* Barycentrics from the Moller-Trumbore test, so that a hit it found is shaded where it found it
 * (the watertight edge functions may disagree on which side of an edge it lies). */
oct_device_inline OctVec3 triangle_barycentrics_mt(oct_private const OctRayState* ray, OctVec3 p0,
                                                   OctVec3 p1, OctVec3 p2) {
  float b1, b2;
  if (triangle_intersect_mt_uv(ray, p0, p1, p2, &b1, &b2) < 0.0f)
    return vec3_make(1.0f / 3.0f, 1.0f / 3.0f, 1.0f / 3.0f);
  return vec3_make(1.0f - b1 - b2, b1, b2);
}

#endif
