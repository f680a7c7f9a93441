// A scene packed into the shared device buffers (core/kernel/base/buffer_list.h), ready for any
// backend's upload: one std::vector per buffer of OCT_SCENE_BUFFERS, plus the scene info.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "octrace/host_buffer.h"
#include "octrace/kernel_types.h"
#include "octrace/octree_layout.h"
#include "octrace/scene.h"

namespace octrace {

struct PreparedScene {
#define OCT_X_HOST_VECTOR(type, name) HostBuffer<type> name;
  OCT_SCENE_BUFFERS(OCT_X_HOST_VECTOR)
#undef OCT_X_HOST_VECTOR
  OctSceneInfo info{};
  LayoutStats layout_stats;
};

// `features` is normally scene.features(); tests may pass OCT_FEATURE_ALL to force the generic
// path. Buffers that would be empty get one zeroed element so every backend can bind them.
// `triangle_slots` is the order of the triangles in their slots (core/kernel/base/buffer_list.h):
// entry s is the triangle in slot s, and the layout's leaf references must be slots of it (a tree
// built with OctreeBuildOptions::triangle_slots, as prepare_run builds); empty:
// slot s holds triangle s. Throws Error if it is not a permutation of the triangles.
PreparedScene prepare_scene(const Scene& scene, const PackedLayout& layout, std::uint32_t features,
                            std::span<const std::uint32_t> triangle_slots = {});
// The same, taking the layout's buffers over instead of copying them (prepare_run).
PreparedScene prepare_scene(const Scene& scene, PackedLayout&& layout, std::uint32_t features,
                            std::span<const std::uint32_t> triangle_slots = {});

// The tri_vertices buffer of `scene` (core/kernel/base/buffer_list.h) from its prims, vertices
// and slot_prims: three entries per slot, its triangle's corners or zeros for a sphere (or for a
// corner index or a primitive outside their buffers, which check_prepared_scene reports).
HostBuffer<float4> tri_vertices_of(const PreparedScene& scene);
// A slot_prims buffer with primitive k in slot k, for scenes put together by hand (tests).
HostBuffer<std::int32_t> slot_prims_in_id_order(std::size_t prim_count);

// The sparse_bounds buffer of `scene` (core/kernel/octree/sparse/format.h, OctSparseBounds) from
// its sparse nodes, leaf references, tri_vertices, spheres and root cube: every node's content
// box (core/src/layouts/sparse_bounds.cpp). One zeroed entry for a scene without sparse nodes.
// prepare_scene fills it, and sets OCT_SPARSE_CONTENT_BOXES, for scenes with triangles.
HostBuffer<OctSparseBounds> sparse_bounds_of(const PreparedScene& scene);

// The sparse_corners buffer of `scene` (core/kernel/octree/sparse/format.h) from its leaf
// references and tri_vertices: 9 rows of OCT_SPARSE_CORNER_STRIDE(prim_refs) floats, each
// reference's triangle corners, coordinate by coordinate. Throws ResourceError when its
// sparse_corner_bytes exceed the memory budget.
HostBuffer<float> sparse_corners_of(const PreparedScene& scene);
std::uint64_t sparse_corner_bytes(std::uint64_t refs);
// Fills sparse_corners and sets OCT_SPARSE_LEAF_CORNERS for a sparse scene of triangles only;
// leaves any other scene alone (prepare_run, PipelineOptions::leaf_corners). Without them the
// packet walk tests every leaf through tri_vertices, with the same hits.
void add_sparse_corners(PreparedScene& scene);
// What a backend that reads no leaf corners (every backend but TBB, Backend::reads_leaf_corners)
// uploads for buffer `b` of `scene`: `b`, or one zeroed entry for sparse_corners; with that, the
// info without OCT_SPARSE_LEAF_CORNERS (cornerless_info), so that no walk reads them.
template <class T>
const HostBuffer<T>& cornerless_buffer(const PreparedScene& scene, const HostBuffer<T>& b) {
  static const HostBuffer<T> unused(1, T{});
  return static_cast<const void*>(&b) == static_cast<const void*>(&scene.sparse_corners) ? unused
                                                                                         : b;
}
inline OctSceneInfo cornerless_info(const OctSceneInfo& info) {
  OctSceneInfo out = info;
  out.sparse.flags &= ~OCT_SPARSE_LEAF_CORNERS;
  return out;
}

// Throws Error naming the backend and the buffer when the info asks for more entries than a
// buffer holds, or a buffer is empty; every backend's upload calls it, since a CPU device would
// read out of bounds rather than fail.
void check_prepared_scene(const PreparedScene& scene, const std::string& backend);

// Path limits of docs/shading.md: secondary generations after the primary hit, and the weight a
// secondary ray must exceed to be traced.
inline constexpr std::uint32_t kDefaultMaxBounces = 5;
inline constexpr float kDefaultMinWeight = 1e-3f;

// Per-frame data: the camera basis by the documented convention, the lights and the path limits
// (frame.max_bounces, frame.min_weight; make_frame sets the defaults above).
struct FrameParams {
  OctFrame frame{};
  std::vector<OctLight> lights;
};

// Throws OptionError("--width"/"--height"/"--fov") for impossible values and Error for a camera
// whose eye equals its target or whose up is parallel to the view direction.
FrameParams make_frame(const Camera& cam, const std::vector<PointLight>& lights,
                       const glm::vec3& background, std::uint32_t width, std::uint32_t height);

}  // namespace octrace
