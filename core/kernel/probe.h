/* Layout probe: writes sizeof and offsetof of every shared struct field, in a fixed order, so a
 * test can compare each backend's compiler with the host's (DESIGN.md section 3). The order is
 * the contract; core/src/struct_layout.cpp computes the host side. */
#ifndef OCT_KERNEL_PROBE_H
#define OCT_KERNEL_PROBE_H

#define OCT_PROBE_FIELDS(X)                                                                     \
  X(OctNode, box) X(OctNode, key) X(OctNode, prim_list) X(OctNode, kind) X(OctNode, level)      \
  X(OctPrim, v0) X(OctPrim, v1) X(OctPrim, v2) X(OctPrim, meta)                                 \
  X(OctMaterial, ambient) X(OctMaterial, diffuse) X(OctMaterial, specular)                      \
  X(OctMaterial, transmit)                                                                      \
  X(OctLight, position) X(OctLight, color)                                                      \
  X(OctSceneInfo, root_box) X(OctSceneInfo, prim_count) X(OctSceneInfo, vertex_count)           \
  X(OctSceneInfo, sphere_count) X(OctSceneInfo, material_count) X(OctSceneInfo, node_count)     \
  X(OctSceneInfo, hash_slots) X(OctSceneInfo, hash_bucket) X(OctSceneInfo, leaf_count)          \
  X(OctSceneInfo, leaf_rows) X(OctSceneInfo, layout) X(OctSceneInfo, traversal)                 \
  X(OctSceneInfo, features) X(OctSceneInfo, max_depth)                                          \
  X(OctFrame, eye) X(OctFrame, forward) X(OctFrame, right) X(OctFrame, up)                      \
  X(OctFrame, background) X(OctFrame, scale_x) X(OctFrame, scale_y) X(OctFrame, width)          \
  X(OctFrame, height) X(OctFrame, light_count)                                                  \
  X(OctRay, org_tmin) X(OctRay, dir_tmax)                                                       \
  X(OctHit, prim) X(OctHit, t) X(OctHit, nodes_visited) X(OctHit, flags)                        \
  X(OctPixel, color) X(OctPixel, hit) X(OctPixel, rays_primary) X(OctPixel, rays_shadow)        \
  X(OctPixel, rays_reflection) X(OctPixel, rays_refraction)

#define OCT_PROBE_STRUCTS(X) \
  X(OctNode) X(OctPrim) X(OctMaterial) X(OctLight) X(OctSceneInfo) X(OctFrame) X(OctRay) \
  X(OctHit) X(OctPixel)

/* out receives first every struct's size, then every field's offset. */
oct_device_inline void entry_probe(oct_global uint32_t *out) {
  uint32_t i = 0u;
#define OCT_X_PROBE_SIZE(T) out[i++] = (uint32_t)sizeof(T);
  OCT_PROBE_STRUCTS(OCT_X_PROBE_SIZE)
#undef OCT_X_PROBE_SIZE
#define OCT_X_PROBE_OFFSET(T, f) out[i++] = (uint32_t)oct_offsetof(T, f);
  OCT_PROBE_FIELDS(OCT_X_PROBE_OFFSET)
#undef OCT_X_PROBE_OFFSET
}

#endif
