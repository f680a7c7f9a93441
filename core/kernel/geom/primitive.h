/* Fetching a primitive and testing it against the ray; the one place that knows how triangles and
 * spheres are stored (thesis Annex B, with the fixed t > 0.001 replaced by the ray's own range). */
#ifndef OCT_KERNEL_GEOM_PRIMITIVE_H
#define OCT_KERNEL_GEOM_PRIMITIVE_H

#include "kernel/base/kernel_globals.h"
#include "kernel/base/variant.h"
#include "kernel/base/vec3.h"
#include "kernel/geom/hit.h"
#include "kernel/geom/ray.h"
#include "kernel/geom/sphere.h"
#include "kernel/geom/triangle.h"

oct_device_inline uint32_t prim_kind(OctPrim p) { return p.meta >> OCT_PRIM_KIND_SHIFT; }
oct_device_inline uint32_t prim_material(OctPrim p) { return p.meta & OCT_PRIM_MATERIAL_MASK; }

/* The sphere in slot `slot` (base/buffer_list.h), or -1 for a triangle, without reading a
 * record: the spheres are the last sphere_count primitives and slots, in order (OctSceneInfo), so
 * the walk's sphere tests make one random load (the sphere), not two (the record, then the
 * sphere). */
oct_device_inline int prim_sphere_index(oct_private const OctKernelGlobals* kg, int slot) {
  uint32_t first = kg->info.prim_count - kg->info.sphere_count;
  return (uint32_t)slot >= first ? (int)((uint32_t)slot - first) : -1;
}

/* The primitive id of slot `slot`, read only for a primitive that was hit: ties are broken and
 * hits reported by primitive id, whatever order the slots are in. A sphere's slot is its id
 * (check_prepared_scene), so a cloud's hits read nothing. */
oct_device_inline int prim_of_slot(oct_private const OctKernelGlobals* kg, int slot) {
  return prim_sphere_index(kg, slot) >= 0 ? slot : oct_fetch(kg, slot_prims, slot);
}

/* Distance to the primitive in slot `id` or a negative value for a miss, by the scene's accuracy
 * choices (base/feature_bits.h). Without spheres among the features the primitive record is not
 * read: every primitive is tested as the triangle of its tri_vertices entries, and a sphere there
 * (a scene whose spheres --features turned off) has three zero corners, a degenerate triangle that
 * is never hit (geom/triangle.h), as the sphere arm below would refuse it. */
oct_device_inline float prim_intersect(oct_private const OctKernelGlobals* kg,
                                       oct_private const OctRayState* ray, int id) {
  if (OCT_HAS_FEATURE(&kg->info, OCT_FEATURE_SPHERES)) {
    int sphere = prim_sphere_index(kg, id);
    if (sphere >= 0) {
      float4 sp = oct_fetch(kg, spheres, sphere);
      if (OCT_HAS_FEATURE(&kg->info, OCT_ACCURACY_SPHERE_QUADRATIC))
        return sphere_intersect_quadratic(ray, sp);
      return sphere_intersect(ray, sp);
    }
  }
  if (!OCT_HAS_FEATURE(&kg->info, OCT_FEATURE_TRIANGLES)) return -1.0f;
  OctVec3 p0 = vec3_from_float4(oct_fetch(kg, tri_vertices, 3 * id));
  OctVec3 p1 = vec3_from_float4(oct_fetch(kg, tri_vertices, 3 * id + 1));
  OctVec3 p2 = vec3_from_float4(oct_fetch(kg, tri_vertices, 3 * id + 2));
  if (OCT_HAS_FEATURE(&kg->info, OCT_ACCURACY_TRI_MT))
    return triangle_intersect_mt(ray, p0, p1, p2);
  return triangle_intersect(ray, p0, p1, p2);
}

oct_device_inline void prim_test(oct_private const OctKernelGlobals* kg,
                                 oct_private const OctRayState* ray, int id,
                                 oct_private OctHitState* hit) {
  float t = prim_intersect(kg, ray, id);
  if (t >= 0.0f) hit_offer(hit, prim_of_slot(kg, id), t);
}

/* Geometric normal at a hit, facing against the ray. */
oct_device_inline OctVec3 prim_normal(oct_private const OctKernelGlobals* kg, int id, OctVec3 pos,
                                      OctVec3 dir) {
  OctPrim p = oct_fetch(kg, prims, id);
  OctVec3 n;
  if (prim_kind(p) == OCT_PRIM_SPHERE) {
    n = vec3_sub(pos, vec3_from_float4(oct_fetch(kg, spheres, p.v0)));
  } else {
    OctVec3 a = vec3_from_float4(oct_fetch(kg, vertices, p.v0));
    OctVec3 b = vec3_from_float4(oct_fetch(kg, vertices, p.v1));
    OctVec3 c = vec3_from_float4(oct_fetch(kg, vertices, p.v2));
    n = vec3_cross(vec3_sub(b, a), vec3_sub(c, a));
  }
  n = vec3_normalize(n);
  return vec3_dot(n, dir) > 0.0f ? vec3_scale(n, -1.0f) : n;
}

#endif
