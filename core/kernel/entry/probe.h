/* Layout probe: writes sizeof and offsetof of every shared struct field, in a fixed order, so a
 * test can compare each backend's compiler with the host's (DESIGN.md section 3). The order is
 * the contract; core/src/struct_layout.cpp computes the host side. */
#ifndef OCT_KERNEL_ENTRY_PROBE_H
#define OCT_KERNEL_ENTRY_PROBE_H

#include "kernel/base/shared_types.h"

/* clang-format 14 never settles on one layout for these two lists. */
/* clang-format off */
#define OCT_PROBE_FIELDS(X)                                                                     \
  X(OctLinearNode, box) X(OctLinearNode, key) X(OctLinearNode, leaf) X(OctLinearNode, kind)    \
  X(OctLinearNode, level) X(OctLinearParams, node_count)                                        \
  X(OctHashNode, box) X(OctHashNode, key) X(OctHashNode, leaf) X(OctHashNode, kind)            \
  X(OctHashNode, level) X(OctHashParams, slots) X(OctHashParams, bucket)                        \
  X(OctLeafMatrixParams, rows) X(OctLeafMatrixParams, columns)                                  \
  X(OctSparseNode, meta) X(OctSparseNode, first) X(OctSparseParams, node_count)                 \
  X(OctSparseParams, prim_refs) X(OctSparseParams, flags)                                       \
  X(OctSparseParams, ref_narrow)                                                                \
  X(OctSparseBounds, lo) X(OctSparseBounds, hi)                                                 \
  X(OctPrim, v0) X(OctPrim, v1) X(OctPrim, v2) X(OctPrim, meta)                                 \
  X(OctPrimNormals, n0) X(OctPrimNormals, n1) X(OctPrimNormals, n2)                             \
  X(OctMaterial, ambient) X(OctMaterial, diffuse) X(OctMaterial, specular)                      \
  X(OctMaterial, transmit)                                                                      \
  X(OctLight, position) X(OctLight, color)                                                      \
  X(OctSceneInfo, root_box) X(OctSceneInfo, prim_count) X(OctSceneInfo, vertex_count)           \
  X(OctSceneInfo, sphere_count) X(OctSceneInfo, material_count) X(OctSceneInfo, layout)         \
  X(OctSceneInfo, traversal) X(OctSceneInfo, features) X(OctSceneInfo, max_depth)               \
  X(OctSceneInfo, linear) X(OctSceneInfo, hash) X(OctSceneInfo, leaf_matrix)                    \
  X(OctSceneInfo, sparse) X(OctSceneInfo, root_origin)                                          \
  X(OctFrame, eye) X(OctFrame, forward) X(OctFrame, right) X(OctFrame, up)                      \
  X(OctFrame, background) X(OctFrame, scale_x) X(OctFrame, scale_y) X(OctFrame, width)          \
  X(OctFrame, height) X(OctFrame, light_count) X(OctFrame, max_bounces)                        \
  X(OctFrame, min_weight) X(OctFrame, shadow_query) X(OctFrame, offset_mode)                   \
  X(OctFrame, offset_epsilon) X(OctFrame, spp) X(OctFrame, first_row) X(OctFrame, row_count)   \
  X(OctFrame, spp_grid)                                                                         \
  X(OctRay, org_tmin) X(OctRay, dir_tmax)                                                       \
  X(OctHit, prim) X(OctHit, t) X(OctHit, nodes_visited) X(OctHit, flags)                        \
  X(OctPixel, color) X(OctPixel, hit) X(OctPixel, rays_primary) X(OctPixel, rays_shadow)        \
  X(OctPixel, rays_reflection) X(OctPixel, rays_refraction) X(OctPixel, prims_tested)

#define OCT_PROBE_STRUCTS(X) \
  X(OctLinearNode) X(OctLinearParams) X(OctHashNode) X(OctHashParams) X(OctLeafMatrixParams) \
  X(OctSparseNode) X(OctSparseParams) X(OctSparseBounds)                                     \
  X(OctPrim) X(OctPrimNormals) X(OctMaterial) X(OctLight) X(OctSceneInfo) X(OctFrame) X(OctRay) \
  X(OctHit) X(OctPixel)
/* clang-format on */

/* out receives first every struct's size, then every field's offset. */
oct_device_inline void entry_probe(oct_global uint32_t* out) {
  uint32_t i = 0u;
#define OCT_X_PROBE_SIZE(T) out[i++] = (uint32_t)sizeof(T);
  OCT_PROBE_STRUCTS(OCT_X_PROBE_SIZE)
#undef OCT_X_PROBE_SIZE
#define OCT_X_PROBE_OFFSET(T, f) out[i++] = (uint32_t)oct_offsetof(T, f);
  OCT_PROBE_FIELDS(OCT_X_PROBE_OFFSET)
#undef OCT_X_PROBE_OFFSET
}

#endif
