/* Phong shading with point lights (thesis section 2.2); no shadow rays yet. */
#ifndef OCT_KERNEL_INTEGRATOR_SHADE_H
#define OCT_KERNEL_INTEGRATOR_SHADE_H

#include "kernel/base/kernel_globals.h"
#include "kernel/base/variant.h"
#include "kernel/base/vec3.h"
#include "kernel/geom/primitive.h"

oct_device_inline OctVec3 shade_phong(oct_private const OctKernelGlobals *kg, OctFrame frame,
                                      int prim, OctVec3 pos, OctVec3 dir) {
  OctPrim p = oct_fetch(kg, prims, prim);
  OctMaterial m = oct_fetch(kg, materials, prim_material(p));
  OctVec3 n = prim_normal(kg, prim, pos, dir);
  OctVec3 view = vec3_scale(dir, -1.0f);
  OctVec3 color = vec3_from_float4(m.ambient);
  for (uint32_t i = 0u; i < frame.light_count; ++i) {
    OctLight light = oct_fetch(kg, lights, i);
    OctVec3 l = vec3_normalize(vec3_sub(vec3_from_float4(light.position), pos));
    float ndotl = vec3_dot(n, l);
    if (ndotl <= 0.0f) continue;
    OctVec3 lc = vec3_from_float4(light.color);
    color = vec3_add(color, vec3_scale(vec3_mul(vec3_from_float4(m.diffuse), lc), ndotl));
    if (OCT_HAS_FEATURE(&kg->info, OCT_FEATURE_SPECULAR)) {
      OctVec3 refl = vec3_sub(vec3_scale(n, 2.0f * ndotl), l);
      float rv = vec3_dot(refl, view);
      if (rv > 0.0f) {
        float s = oct_powf(rv, m.specular.w);
        color = vec3_add(color, vec3_scale(vec3_mul(vec3_from_float4(m.specular), lc), s));
      }
    }
  }
  return color;
}

#endif
