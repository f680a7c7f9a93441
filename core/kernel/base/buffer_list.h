/* The one list of device buffers: X(type, name). It drives the kernel globals struct, host
 * uploads, CUDA parameters and OpenCL kernel arguments. Geometry first, then each layout's own
 * buffers (listed in its format.h), then the per-frame lights. A buffer that the scene's layout
 * does not use is bound with one zeroed element.
 *
 * tri_vertices holds each primitive's three corners again, one primitive per slot (entries 3 s ..
 * 3 s + 2: vertices[v0], vertices[v1], vertices[v2] of slot s's triangle, zeros for a sphere), so
 * that a triangle test reads 48 contiguous bytes by its slot instead of the primitive record and
 * then three scattered vertices. slot_prims[s] is the primitive in slot s. The layouts' leaf
 * references are slots, and a hit is recorded by its primitive id (geom/primitive.h). For scenes
 * of kMortonSlotsMinTriangles triangles or more prepare_run puts the triangles in their slots in
 * the Morton order of their centroids (SlotOrder, octrace/pipeline.h), so that the triangles of a
 * leaf lie close together in tri_vertices; else slot k holds triangle k. The spheres are the last
 * slots, each in the slot of its own id. prepare_scene fills both; check_prepared_scene checks them
 * against the prims. */
#ifndef OCT_KERNEL_BASE_BUFFER_LIST_H
#define OCT_KERNEL_BASE_BUFFER_LIST_H

#include "kernel/base/shared_types.h"

#define OCT_GEOMETRY_BUFFERS(X)   \
  X(float4, vertices)             \
  X(float4, spheres)              \
  X(OctPrim, prims)               \
  X(float4, tri_vertices)         \
  X(int32_t, slot_prims)          \
  X(OctPrimNormals, prim_normals) \
  X(float4, normals)              \
  X(OctMaterial, materials)

/* Every layout's buffers. A new layout appends its OCT_<NAME>_BUFFERS here. */
#define OCT_LAYOUT_BUFFERS(X) \
  OCT_LINEAR_BUFFERS(X)       \
  OCT_HASH_BUFFERS(X)         \
  OCT_LEAF_MATRIX_BUFFERS(X)  \
  OCT_SPARSE_BUFFERS(X)

#define OCT_SCENE_BUFFERS(X) OCT_GEOMETRY_BUFFERS(X) OCT_LAYOUT_BUFFERS(X)

#define OCT_FRAME_BUFFERS(X) X(OctLight, lights)

#define OCT_ALL_BUFFERS(X) OCT_SCENE_BUFFERS(X) OCT_FRAME_BUFFERS(X)

#endif
