/* Shared structs: the bytes that cross between host and device, apart from each layout's own
 * records (octree/<layout>/format.h).
 *
 * Rules (DESIGN.md section 3): only uint32_t, int32_t, float and 16-byte aligned float4 fields;
 * no float3, bool, size_t or pointers; links are indices. Every struct has a byte-accounting
 * comment and a static size assert, and tests/test_probe_struct_layout.cpp compares these sizes
 * and offsets with what each backend's compiler reports (entry/probe.h). */
#ifndef OCT_KERNEL_BASE_SHARED_TYPES_H
#define OCT_KERNEL_BASE_SHARED_TYPES_H

#include "kernel/base/ids.h"
#include "kernel/octree/hash/format.h"
#include "kernel/octree/leaf_matrix/format.h"
#include "kernel/octree/linear/format.h"
#include "kernel/octree/sparse/format.h"

/* Primitive kinds, stored in the top four bits of OctPrim.meta. */
#define OCT_PRIM_TRIANGLE 0u
#define OCT_PRIM_SPHERE 1u
#define OCT_PRIM_KIND_SHIFT 28
#define OCT_PRIM_MATERIAL_MASK 0x0fffffffu

/* The most secondary generations a path may have; bounds the path stack (integrator/path.h). */
#define OCT_MAX_BOUNCES_LIMIT 16

/* How shadow rays are traced: the any-hit occlusion query (the default), or a closest-hit query,
 * kept so a benchmark can measure what the early exit saves; both give the same image. */
#define OCT_SHADOW_QUERY_ANY_HIT 0u
#define OCT_SHADOW_QUERY_CLOSEST_HIT 1u

/* Where a secondary ray (shadow, reflection, refraction) starts (docs/accuracy.md): the surface
 * point pushed off by its rounding-error bound (pbrt-v4, the default); the point itself with a
 * fixed tmin of offset_epsilon world units (the thesis's t > 0.001); or the point with tmin 0. */
#define OCT_OFFSET_ERROR_BOUND 0u
#define OCT_OFFSET_EPSILON 1u
#define OCT_OFFSET_NONE 2u

/* The most samples per pixel (--spp). */
#define OCT_MAX_SPP 1024u

/* Pixel flags. */
#define OCT_PIXEL_QUEUE_OVERFLOW 1u

/* One primitive. A triangle names three vertices; a sphere names its entry in the spheres buffer
 * in v0 and stores -1 in v1 and v2. The triangles come first and the spheres last, in the order of
 * the spheres buffer: primitive prim_count - sphere_count + i is sphere i (its v0 is i). The walk
 * relies on that order to find a sphere without reading its record (geom/primitive.h,
 * prim_sphere_index); prepare_scene writes it, and a scene packed by hand must keep it.
 *   bytes 0..11 v0, v1, v2  vertex indices (triangle) or sphere index (sphere)
 *   bytes 12..15 meta       bits 0..27 material index, bits 28..31 OCT_PRIM_* kind
 * 16 bytes. */
typedef struct OctPrim {
  int32_t v0;
  int32_t v1;
  int32_t v2;
  uint32_t meta;
} OctPrim;
OCT_STATIC_ASSERT(sizeof(OctPrim) == 16, oct_prim_size);

/* Per-corner shading normals of one primitive: indices into the normals buffer, -1 where a
 * corner has none (then the primitive shades with its geometric normal). Spheres store -1.
 *   bytes 0..11 n0, n1, n2   normal index of corner v0, v1, v2
 *   bytes 12..15 pad
 * 16 bytes. */
typedef struct OctPrimNormals {
  int32_t n0;
  int32_t n1;
  int32_t n2;
  int32_t pad;
} OctPrimNormals;
OCT_STATIC_ASSERT(sizeof(OctPrimNormals) == 16, oct_prim_normals_size);

/* Phong material plus the Whitted terms (docs/shading.md).
 *   bytes  0..15 ambient   rgb, w unused
 *   bytes 16..31 diffuse   rgb, w = reflectivity
 *   bytes 32..47 specular  rgb, w = shininess exponent
 *   bytes 48..63 transmit  x = transparency, y = index of refraction, z, w unused
 * 64 bytes. */
typedef struct OctMaterial {
  float4 ambient;
  float4 diffuse;
  float4 specular;
  float4 transmit;
} OctMaterial;
OCT_STATIC_ASSERT(sizeof(OctMaterial) == 64, oct_material_size);

/* Point light. bytes 0..15 position xyz (w unused); 16..31 colour rgb (w unused). 32 bytes. */
typedef struct OctLight {
  float4 position;
  float4 color;
} OctLight;
OCT_STATIC_ASSERT(sizeof(OctLight) == 32, oct_light_size);

/* Everything about the resident scene that is not a buffer; uploaded once with it. Each layout
 * keeps its own parameters in its own 16-byte block, so a new layout adds a block and leaves the
 * others alone.
 *   bytes  0..15 root_box   centre xyz and half-size of the root cube, relative to root_origin
 *   bytes 16..31 prim_count, vertex_count, sphere_count, material_count
 *   bytes 32..47 layout, traversal, features (OCT_LAYOUT_*, OCT_TRAVERSAL_*, OCT_FEATURE_* bits),
 *                max_depth
 *   bytes 48..63 linear      OctLinearParams (octree/linear/format.h)
 *   bytes 64..79 hash        OctHashParams (octree/hash/format.h)
 *   bytes 80..95 leaf_matrix OctLeafMatrixParams (octree/leaf_matrix/format.h)
 *   bytes 96..111 sparse     OctSparseParams (octree/sparse/format.h)
 *   bytes 112..127 root_origin xyz: the origin of every node's cube (octree/cell_ray.h), w unused
 * 128 bytes. */
typedef struct OctSceneInfo {
  float4 root_box;
  uint32_t prim_count;
  uint32_t vertex_count;
  uint32_t sphere_count;
  uint32_t material_count;
  uint32_t layout;
  uint32_t traversal;
  uint32_t features;
  uint32_t max_depth;
  OctLinearParams linear;
  OctHashParams hash;
  OctLeafMatrixParams leaf_matrix;
  OctSparseParams sparse;
  float4 root_origin;
} OctSceneInfo;
OCT_STATIC_ASSERT(sizeof(OctSceneInfo) == 128, oct_scene_info_size);

/* Per-frame parameters: the camera basis (computed once on the host by the documented
 * convention, docs/camera.md), the light count and the path limits (docs/shading.md). Only this
 * struct and the lights cross per frame.
 *   bytes  0..15 eye        xyz, w unused
 *   bytes 16..31 forward    unit, w unused
 *   bytes 32..47 right      unit, w unused
 *   bytes 48..63 up         true up, unit, w unused
 *   bytes 64..79 background rgb, w unused
 *   bytes 80..95 scale_x = tan(fov/2)*W/H, scale_y = tan(fov/2), width, height
 *   bytes 96..111 light_count; max_bounces (secondary generations after the primary hit, at most
 *                 OCT_MAX_BOUNCES_LIMIT); min_weight (the contribution cut-off: a secondary ray
 *                 whose weight is not above it is not traced); shadow_query (OCT_SHADOW_QUERY_*)
 *   bytes 112..127 offset_mode (OCT_OFFSET_*: how secondary rays leave a surface);
 *                 offset_epsilon (world-space tmin of OCT_OFFSET_EPSILON); spp (samples per pixel,
 *                 1 to OCT_MAX_SPP: 1 is the pixel centre, more are stratified jitter,
 *                 camera/camera.h); first_row
 *   bytes 128..143 row_count; spp_grid (the side m of the largest m x m grid with m^2 <= spp,
 *                 computed once per frame on the host, camera/camera.h); two pad words. A launch
 * renders the band of image rows first_row
 *                 .. first_row + row_count - 1 of the width x height image, into a buffer of
 *                 width x row_count pixels whose row 0 is image row first_row; a whole frame is
 *                 first_row 0, row_count = height. Bands let ranks split an image (docs/
 *                 distributed.md) and give pixels bit-identical to the whole frame's, since the
 *                 camera maps the image row, not the buffer row.
 * 144 bytes. */
typedef struct OctFrame {
  float4 eye;
  float4 forward;
  float4 right;
  float4 up;
  float4 background;
  float scale_x;
  float scale_y;
  uint32_t width;
  uint32_t height;
  uint32_t light_count;
  uint32_t max_bounces;
  float min_weight;
  uint32_t shadow_query;
  uint32_t offset_mode;
  float offset_epsilon;
  uint32_t spp;
  uint32_t first_row;
  uint32_t row_count;
  uint32_t spp_grid;
  uint32_t pad1;
  uint32_t pad2;
} OctFrame;
OCT_STATIC_ASSERT(sizeof(OctFrame) == 144, oct_frame_size);

/* A ray of `octrace trace`: bytes 0..15 origin xyz and tmin (w); 16..31 direction xyz and tmax
 * (w). The direction need not be unit; t is measured in units of it. 32 bytes. */
typedef struct OctRay {
  float4 org_tmin;
  float4 dir_tmax;
} OctRay;
OCT_STATIC_ASSERT(sizeof(OctRay) == 32, oct_ray_size);

/* Closest hit of one ray: prim (-1 for a miss), t, and the nodes the traversal visited, plus
 * flags (OCT_PIXEL_*). 16 bytes. */
typedef struct OctHit {
  int32_t prim;
  float t;
  uint32_t nodes_visited;
  uint32_t flags;
} OctHit;
OCT_STATIC_ASSERT(sizeof(OctHit) == 16, oct_hit_size);

/* One rendered pixel.
 *   bytes  0..15 color         linear rgb, w = 1
 *   bytes 16..31 hit           closest primary hit (OctHit)
 *   bytes 32..47 rays          primary, shadow, reflection, refraction rays traced for this pixel,
 *                              counted by the trace calls themselves (integrator/trace.h)
 *   bytes 48..51 prims_tested  primitive tests of the primary ray (with nodes_visited in hit, the
 *                              traversal's work per ray)
 *   bytes 52..63 padding
 * 64 bytes. Per-pixel counters avoid atomics and are summed on the host. */
typedef struct OctPixel {
  float4 color;
  OctHit hit;
  uint32_t rays_primary;
  uint32_t rays_shadow;
  uint32_t rays_reflection;
  uint32_t rays_refraction;
  uint32_t prims_tested;
  uint32_t pad0;
  uint32_t pad1;
  uint32_t pad2;
} OctPixel;
OCT_STATIC_ASSERT(sizeof(OctPixel) == 64, oct_pixel_size);

#endif
