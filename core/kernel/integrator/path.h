/* The Whitted path of one pixel without recursion (docs/shading.md): a fixed stack of pending
 * rays with scalar weights, bounded by the frame's max_bounces (at most OCT_MAX_BOUNCES_LIMIT)
 * and cut off below its min_weight. Depth first, so the stack never holds more than one pending
 * ray per generation plus the one being traced. */
#ifndef OCT_KERNEL_INTEGRATOR_PATH_H
#define OCT_KERNEL_INTEGRATOR_PATH_H

#include "kernel/base/kernel_globals.h"
#include "kernel/base/variant.h"
#include "kernel/base/vec3.h"
#include "kernel/geom/hit.h"
#include "kernel/geom/surface.h"
#include "kernel/integrator/shade.h"
#include "kernel/integrator/trace.h"

#define OCT_PATH_STACK_SIZE (OCT_MAX_BOUNCES_LIMIT + 1)
#define OCT_RAY_PRIMARY 0
#define OCT_RAY_REFLECTION 1
#define OCT_RAY_REFRACTION 2

typedef struct OctPathRay {
  OctVec3 org;
  OctVec3 dir;
  float tmin;
  float weight;
  uint32_t depth;
  int kind; /* OCT_RAY_* */
} OctPathRay;

oct_device_inline OctPathRay path_ray(OctVec3 org, OctVec3 dir, float tmin, float weight,
                                      uint32_t depth, int kind) {
  OctPathRay r;
  r.org = org;
  r.dir = dir;
  r.tmin = tmin;
  r.weight = weight;
  r.depth = depth;
  r.kind = kind;
  return r;
}

/* Exact dielectric Fresnel reflectance for unpolarised light, with cos_i > 0 on the incident side,
 * eta = n_incident / n_transmitted; sets *cos_t and returns 1 (total internal reflection, with
 * *cos_t = 0) when no ray is transmitted. */
oct_device_inline float fresnel_dielectric(float cos_i, float eta, oct_private float* cos_t) {
  float sin2_t = eta * eta * (1.0f - cos_i * cos_i);
  if (sin2_t >= 1.0f) {
    *cos_t = 0.0f;
    return 1.0f;
  }
  float ct = oct_sqrtf(1.0f - sin2_t);
  float rs = (eta * cos_i - ct) / (eta * cos_i + ct);
  float rp = (cos_i - eta * ct) / (cos_i + eta * ct);
  *cos_t = ct;
  return 0.5f * (rs * rs + rp * rp);
}

/* Mirror direction of the unit direction d about the unit normal n. */
oct_device_inline OctVec3 reflect_direction(OctVec3 d, OctVec3 n) {
  return vec3_sub(d, vec3_scale(n, 2.0f * vec3_dot(d, n)));
}

/* Transmitted direction of the unit direction d through a surface with unit normal n facing
 * against d, given eta and the cosines fresnel_dielectric worked with (Snell's law). */
oct_device_inline OctVec3 refract_direction(OctVec3 d, OctVec3 n, float eta, float cos_i,
                                            float cos_t) {
  return vec3_add(vec3_scale(d, eta), vec3_scale(n, eta * cos_i - cos_t));
}

/* The colour of the primary ray (org, dir); its closest hit goes to *primary, every traced ray is
 * counted in px's rays_* fields. With primary_traced, *primary already holds that hit (the
 * caller traced the ray, trace_closest's or trace_closest_packet's record of it), and it is
 * counted without being traced again. */
oct_device_inline OctVec3 path_radiance(oct_private const OctKernelGlobals* kg, OctFrame frame,
                                        OctVec3 org, OctVec3 dir, oct_private OctHitState* primary,
                                        int primary_traced, oct_private OctPixel* px) {
  OctPathRay stack[OCT_PATH_STACK_SIZE];
  int top = 0;
  uint32_t max_bounces =
      frame.max_bounces < OCT_MAX_BOUNCES_LIMIT ? frame.max_bounces : OCT_MAX_BOUNCES_LIMIT;
  OctVec3 color = vec3_make(0.0f, 0.0f, 0.0f);
  OctVec3 background = vec3_from_float4(frame.background);
  stack[top++] = path_ray(org, dir, 0.0f, 1.0f, 0u, OCT_RAY_PRIMARY);
  while (top > 0) {
    OctPathRay r = stack[--top];
    oct_private uint32_t* counter = r.kind == OCT_RAY_PRIMARY      ? &px->rays_primary
                                    : r.kind == OCT_RAY_REFLECTION ? &px->rays_reflection
                                                                   : &px->rays_refraction;
    OctHitState hit;
    if (r.kind == OCT_RAY_PRIMARY && primary_traced) {
      hit = *primary;
      *counter += 1u;
    } else {
      hit = trace_closest(kg, r.org, r.dir, r.tmin, OCT_INFINITY, counter);
    }
    if (r.kind == OCT_RAY_PRIMARY) *primary = hit;
    if (hit.prim < 0) {
      color = vec3_add(color, vec3_scale(background, r.weight));
      continue;
    }
    OctSurface s = surface_at(kg, r.org, r.dir, hit.prim, hit.t);
    color =
        vec3_add(color, vec3_scale(shade_local(kg, frame, &s, r.dir, &px->rays_shadow), r.weight));
    if (r.depth >= max_bounces) continue;
    OctMaterial m = oct_fetch(kg, materials, s.material);
    float kr = OCT_HAS_FEATURE(&kg->info, OCT_FEATURE_REFLECTION) ? m.diffuse.w : 0.0f;
    float kt = OCT_HAS_FEATURE(&kg->info, OCT_FEATURE_REFRACTION) ? m.transmit.x : 0.0f;
    if (!(kr > 0.0f) && !(kt > 0.0f)) continue;
    OctVec3 d = vec3_normalize(r.dir);
    float cos_i = -vec3_dot(d, s.ns);
    float fresnel = 0.0f, cos_t = 0.0f, eta = 1.0f;
    if (kt > 0.0f) {
      int entering = vec3_dot(d, s.n_out) < 0.0f;
      eta = entering ? 1.0f / m.transmit.y : m.transmit.y;
      fresnel = fresnel_dielectric(cos_i, eta, &cos_t);
      float wt = r.weight * kt * (1.0f - fresnel);
      if (fresnel < 1.0f && wt > frame.min_weight && top < OCT_PATH_STACK_SIZE) {
        OctVec3 t = refract_direction(d, s.ns, eta, cos_i, cos_t);
        stack[top++] = path_ray(spawn_origin(frame.offset_mode, &s, t), t,
                                spawn_tmin(frame.offset_mode, frame.offset_epsilon, t), wt,
                                r.depth + 1u, OCT_RAY_REFRACTION);
      }
    }
    float wr = r.weight * (kr + kt * fresnel);
    if (wr > frame.min_weight && top < OCT_PATH_STACK_SIZE) {
      OctVec3 refl = reflect_direction(d, s.ns);
      stack[top++] = path_ray(spawn_origin(frame.offset_mode, &s, refl), refl,
                              spawn_tmin(frame.offset_mode, frame.offset_epsilon, refl), wr,
                              r.depth + 1u, OCT_RAY_REFLECTION);
    }
  }
  return color;
}

#endif
