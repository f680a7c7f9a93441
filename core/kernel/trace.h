/* Closest hit of one ray through the scene's layout and traversal. */
#ifndef OCT_KERNEL_TRACE_H
#define OCT_KERNEL_TRACE_H

oct_device_inline OctHitState trace_closest(oct_private const OctKernelGlobals *kg, OctVec3 org,
                                            OctVec3 dir, float tmin, float tmax) {
  OctHitState hit = hit_init();
  if (!ray_is_valid(org, dir, tmin, tmax)) return hit;
  OctRayState ray = ray_setup(org, dir, tmin, tmax);
  if (OCT_LAYOUT_IS(kg, OCT_LAYOUT_EXHAUSTIVE)) {
    traverse_exhaustive(kg, &ray, &hit);
  } else {
    traverse_bfs(kg, &ray, &hit);
  }
  return hit;
}

#endif
