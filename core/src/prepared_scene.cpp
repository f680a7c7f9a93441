#include "octrace/prepared_scene.h"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <span>
#include <utility>
#include <vector>

#include "octrace/accuracy.h"
#include "octrace/error.h"
#include "octrace/file_io.h"
#include "parallel_fill.h"
#include "triangle_slots.h"

namespace octrace {

namespace {

float4 f4(const glm::vec3& v, float w = 0.0f) { return float4{v.x, v.y, v.z, w}; }

// Every backend binds every buffer, so none may be empty.
template <class T>
void never_empty(HostBuffer<T>& v) {
  if (v.empty()) v.push_back(T{});
}

}  // namespace

PreparedScene prepare_scene(const Scene& scene, const PackedLayout& layout, std::uint32_t features,
                            std::span<const std::uint32_t> triangle_slots) {
  PackedLayout copy = layout;
  return prepare_scene(scene, std::move(copy), features, triangle_slots);
}

// Every large buffer is allocated by sized_for_filling and filled right after, in parallel: on the
// development VM a first touch page by page cost more than filling them (half of the bunny's
// prepare_scene), and this is part of the build time that bench_peer compares with Embree's.
PreparedScene prepare_scene(const Scene& scene, PackedLayout&& layout, std::uint32_t features,
                            std::span<const std::uint32_t> triangle_slots) {
  PreparedScene p;
  const std::size_t triangles = scene.triangles.size();
  check_triangle_slots(scene, triangle_slots);
  p.slot_prims = sized_for_filling<std::int32_t>(scene.prim_count());
  for_blocks(scene.prim_count(), [&](std::size_t s) {
    p.slot_prims[s] =
        static_cast<std::int32_t>(s < triangles && !triangle_slots.empty() ? triangle_slots[s] : s);
  });
  p.vertices = sized_for_filling<float4>(scene.vertices.size());
  for_blocks(scene.vertices.size(), [&](std::size_t i) { p.vertices[i] = f4(scene.vertices[i]); });
  p.spheres = sized_for_filling<float4>(scene.spheres.size());
  for_blocks(scene.spheres.size(), [&](std::size_t i) {
    p.spheres[i] = f4(scene.spheres[i].centre, scene.spheres[i].radius);
  });
  // Shading normals per triangle corner (docs/shading.md); a triangle without them, and every
  // sphere, shades with its geometric normal.
  p.prims = sized_for_filling<OctPrim>(scene.prim_count());
  p.prim_normals = sized_for_filling<OctPrimNormals>(scene.prim_count());
  for_blocks(scene.prim_count(), [&](std::size_t i) {
    if (i < triangles) {
      const Triangle& t = scene.triangles[i];
      p.prims[i] = OctPrim{static_cast<std::int32_t>(t.v[0]), static_cast<std::int32_t>(t.v[1]),
                           static_cast<std::int32_t>(t.v[2]),
                           (OCT_PRIM_TRIANGLE << OCT_PRIM_KIND_SHIFT) | t.material};
      p.prim_normals[i] = t.has_normals() ? OctPrimNormals{static_cast<std::int32_t>(t.n[0]),
                                                           static_cast<std::int32_t>(t.n[1]),
                                                           static_cast<std::int32_t>(t.n[2]), -1}
                                          : OctPrimNormals{-1, -1, -1, -1};
    } else {
      const Sphere& s = scene.spheres[i - triangles];
      p.prims[i] = OctPrim{static_cast<std::int32_t>(i - triangles), -1, -1,
                           (OCT_PRIM_SPHERE << OCT_PRIM_KIND_SHIFT) | s.material};
      p.prim_normals[i] = OctPrimNormals{-1, -1, -1, -1};
    }
  });
  p.normals = sized_for_filling<float4>(scene.normals.size());
  for_blocks(scene.normals.size(), [&](std::size_t i) { p.normals[i] = f4(scene.normals[i]); });
  for (const auto& m : scene.materials)
    p.materials.push_back(OctMaterial{f4(m.ambient), f4(m.diffuse, m.reflectivity),
                                      f4(m.specular, m.shininess),
                                      float4{m.transparency, m.ior, 0.0f, 0.0f}});
#define OCT_X_COPY_LAYOUT_BUFFER(type, name) p.name = std::move(layout.name);
  OCT_LAYOUT_BUFFERS(OCT_X_COPY_LAYOUT_BUFFER)
#undef OCT_X_COPY_LAYOUT_BUFFER

  OctSceneInfo& info = p.info;
  info.root_box = layout.root_box;
  info.root_origin = layout.root_origin;
  info.prim_count = static_cast<std::uint32_t>(scene.prim_count());
  info.vertex_count = static_cast<std::uint32_t>(scene.vertices.size());
  info.sphere_count = static_cast<std::uint32_t>(scene.spheres.size());
  info.material_count = static_cast<std::uint32_t>(scene.materials.size());
  info.linear = layout.linear_params;
  info.hash = layout.hash_params;
  info.leaf_matrix = layout.matrix_params;
  info.sparse = layout.sparse_params;
  info.layout = static_cast<std::uint32_t>(layout.layout);
  info.traversal = OCT_TRAVERSAL_BFS;
  info.features = features;
  info.max_depth = static_cast<std::uint32_t>(layout.max_depth);
  p.layout_stats = layout.stats;

  p.tri_vertices = tri_vertices_of(p);
  // Content boxes for scenes with triangles only: on the point clouds they cost more than they
  // culled (docs/decisions.md, content boxes), and the walk then ignores them.
  if (info.layout == OCT_LAYOUT_SPARSE && !scene.triangles.empty()) {
    p.sparse_bounds = sparse_bounds_of(p);
    info.sparse.flags |= OCT_SPARSE_CONTENT_BOXES;
  } else if (info.layout == OCT_LAYOUT_SPARSE) {
    // The packing counted a box per node (sparse_layout_bytes), before the scene's kinds were
    // known.
    p.layout_stats.bytes -= std::uint64_t{info.sparse.node_count} * sizeof(OctSparseBounds);
  }
#define OCT_X_NEVER_EMPTY(type, name) never_empty(p.name);
  OCT_SCENE_BUFFERS(OCT_X_NEVER_EMPTY)
#undef OCT_X_NEVER_EMPTY
  return p;
}

namespace {

// Entry 3 s + c of tri_vertices: corner c of the primitive in slot s, or zeros (see
// tri_vertices_of).
float4 tri_vertex(const PreparedScene& scene, std::size_t s, int c) {
  const std::int32_t k = s < scene.slot_prims.size() ? scene.slot_prims[s] : -1;
  if (k < 0 || static_cast<std::size_t>(k) >= scene.prims.size()) return float4{0, 0, 0, 0};
  const OctPrim& p = scene.prims[static_cast<std::size_t>(k)];
  const std::int32_t v = c == 0 ? p.v0 : (c == 1 ? p.v1 : p.v2);
  const bool triangle = (p.meta >> OCT_PRIM_KIND_SHIFT) == OCT_PRIM_TRIANGLE;
  return triangle && v >= 0 && static_cast<std::size_t>(v) < scene.vertices.size()
             ? scene.vertices[static_cast<std::size_t>(v)]
             : float4{0, 0, 0, 0};
}

}  // namespace

HostBuffer<float4> tri_vertices_of(const PreparedScene& scene) {
  HostBuffer<float4> out = sized_for_filling<float4>(3 * scene.prims.size());
  for_blocks(scene.prims.size(), [&](std::size_t s) {
    for (int c = 0; c < 3; ++c) out[3 * s + c] = tri_vertex(scene, s, c);
  });
  return out;
}

std::uint64_t sparse_corner_bytes(std::uint64_t refs) {
  return 9 * std::uint64_t{OCT_SPARSE_CORNER_STRIDE(refs)} * sizeof(float);
}

namespace {

// Entries r of the nine rows of sparse_corners: the corners of leaf reference r's triangle,
// coordinate by coordinate (its tri_vertices entries), zeros for a slot outside them.
void reference_corners(const PreparedScene& scene, std::size_t r, float* out) {
  const std::int32_t slot = sparse_ref_at(scene, scene.info.sparse.ref_narrow, r);
  const std::size_t s = slot >= 0 ? static_cast<std::size_t>(slot) : scene.tri_vertices.size();
  for (int v = 0; v < 3; ++v) {
    const float4 c =
        3 * s + 2 < scene.tri_vertices.size() ? scene.tri_vertices[3 * s + v] : float4{0, 0, 0, 0};
    out[3 * v] = c.x;
    out[3 * v + 1] = c.y;
    out[3 * v + 2] = c.z;
  }
}

}  // namespace

HostBuffer<float> sparse_corners_of(const PreparedScene& scene) {
  const OctSceneInfo& i = scene.info;
  const std::uint32_t refs = i.sparse.prim_refs;
  const std::size_t stride = OCT_SPARSE_CORNER_STRIDE(refs);
  // The message only when it is needed: a small scene's whole build takes some microseconds.
  const std::uint64_t bytes = sparse_corner_bytes(refs);
  if (bytes > memory_budget())
    require_memory(fmt::format("the leaf corners of {} sparse leaf references", refs), bytes);
  HostBuffer<float> out(9 * stride, 0.0f);
  for_blocks(refs, [&](std::size_t r) {
    float c[9];
    reference_corners(scene, r, c);
    for (std::size_t row = 0; row < 9; ++row) out[row * stride + r] = c[row];
  });
  return out;
}

void add_sparse_corners(PreparedScene& scene) {
  OctSceneInfo& i = scene.info;
  // packet_leaf_blocks tests triangles alone.
  if (i.layout != OCT_LAYOUT_SPARSE || i.sphere_count != 0 || i.prim_count == 0) return;
  // The kernel indexes the rows with a signed 32-bit int (traverse_packet.h).
  if (9 * std::uint64_t{OCT_SPARSE_CORNER_STRIDE(i.sparse.prim_refs)} >
      static_cast<std::uint64_t>(std::numeric_limits<std::int32_t>::max()))
    return;
  scene.sparse_corners = sparse_corners_of(scene);
  i.sparse.flags |= OCT_SPARSE_LEAF_CORNERS;
}

HostBuffer<std::int32_t> slot_prims_in_id_order(std::size_t prim_count) {
  HostBuffer<std::int32_t> out(prim_count);
  for (std::size_t s = 0; s < prim_count; ++s) out[s] = static_cast<std::int32_t>(s);
  return out;
}

namespace {

// The packet walk tests a leaf's triangles from sparse_corners instead of tri_vertices, where the
// scene has them: each entry must be its reference's corner, and the scene must hold no sphere
// (that walk tests triangles only).
void check_sparse_corners(const PreparedScene& scene, const std::string& backend) {
  const OctSceneInfo& i = scene.info;
  if (i.sphere_count != 0)
    throw Error(fmt::format("{} upload: sparse leaf corners in a scene with {} spheres", backend,
                            i.sphere_count));
  const std::size_t stride = OCT_SPARSE_CORNER_STRIDE(i.sparse.prim_refs);
  if (scene.sparse_corners.size() < 9 * stride)
    throw Error(
        fmt::format("{} upload: sparse_corners holds {} entries, not the 9 rows of {} "
                    "that {} references need",
                    backend, scene.sparse_corners.size(), stride, i.sparse.prim_refs));
  // Entry by entry, without a second copy of the buffer.
  for (std::size_t r = 0; r < stride; ++r) {
    float want[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
    if (r < i.sparse.prim_refs) reference_corners(scene, r, want);
    for (std::size_t row = 0; row < 9; ++row) {
      const std::size_t k = row * stride + r;
      if (std::bit_cast<std::uint32_t>(want[row]) !=
          std::bit_cast<std::uint32_t>(scene.sparse_corners[k]))
        throw Error(
            fmt::format("{} upload: sparse_corners entry {} (row {}, reference {}) is not "
                        "its reference's corner (sparse_corners_of gives the buffer)",
                        backend, k, row, r));
    }
  }
}

// The kernel follows the sparse layout's links without bounds checks, so every link is checked
// once here: children and leaf ranges inside their buffers, primitive ids below prim_count.
void check_sparse_links(const PreparedScene& scene, const std::string& backend) {
  const OctSceneInfo& i = scene.info;
  if (i.sparse.node_count == 0)
    throw Error(fmt::format("{} upload: a sparse layout needs at least its root node", backend));
  for (std::uint32_t k = 0; k < i.sparse.node_count; ++k) {
    const OctSparseNode& n = scene.sparse_nodes[k];
    std::uint64_t end = 0, limit = 0;
    const char* what = "";
    if (n.meta & OCT_SPARSE_LEAF_BIT) {
      end = std::uint64_t{n.first} + (n.meta & ~OCT_SPARSE_LEAF_BIT);
      limit = i.sparse.prim_refs;
      what = "primitive references";
    } else {
      if (n.meta > 0xffu)
        throw Error(fmt::format("{} upload: sparse node {} has meta bits above its child mask",
                                backend, k));
      end = std::uint64_t{n.first} + static_cast<std::uint64_t>(std::popcount(n.meta));
      limit = i.sparse.node_count;
      what = "nodes";
      // Children come after their parent, so no walk can loop.
      if (n.meta != 0 && n.first <= k)
        throw Error(
            fmt::format("{} upload: sparse node {} links back to node {}", backend, k, n.first));
    }
    if (end > limit)
      throw Error(fmt::format("{} upload: sparse node {} reaches {} {} of {}", backend, k, what,
                              end, limit));
  }
  for (std::uint32_t r = 0; r < i.sparse.prim_refs; ++r) {
    const std::int32_t id = sparse_ref_at(scene, i.sparse.ref_narrow, r);
    if (id < 0 || static_cast<std::uint32_t>(id) >= i.prim_count)
      throw Error(fmt::format("{} upload: sparse leaf reference {} names primitive {} of {}",
                              backend, r, id, i.prim_count));
  }
}

}  // namespace

void check_prepared_scene(const PreparedScene& scene, const std::string& backend) {
#define OCT_X_NONEMPTY(type, bname)                                                        \
  if (scene.bname.empty())                                                                 \
    throw Error(fmt::format("{} upload: the prepared scene's " #bname " buffer is empty; " \
                            "prepare_scene gives every buffer at least one element",       \
                            backend));
  OCT_SCENE_BUFFERS(OCT_X_NONEMPTY)
#undef OCT_X_NONEMPTY
  const OctSceneInfo& i = scene.info;
  auto within = [&](const char* what, std::uint64_t need, std::size_t have) {
    if (need > have)
      throw Error(
          fmt::format("{} upload: the scene info asks for {} {} entries but the buffer holds {}",
                      backend, need, what, have));
  };
  within("prims", i.prim_count, scene.prims.size());
  within("prim_normals", i.prim_count, scene.prim_normals.size());
  for (std::size_t k = 0; k < std::min<std::size_t>(i.prim_count, scene.prim_normals.size()); ++k) {
    const OctPrimNormals& n = scene.prim_normals[k];
    for (std::int32_t idx : {n.n0, n.n1, n.n2})
      if (idx < -1 || (idx >= 0 && static_cast<std::size_t>(idx) >= scene.normals.size()))
        throw Error(fmt::format("{} upload: primitive {} names normal {} of {}", backend, k, idx,
                                scene.normals.size()));
  }
  within("vertices", i.vertex_count, scene.vertices.size());
  // Every primitive in one slot, and the spheres in the slots of their ids (geom/primitive.h):
  // the kernel reads a slot's primitive without a bounds check.
  within("slot_prims", i.prim_count, scene.slot_prims.size());
  {
    std::vector<bool> seen(i.prim_count, false);
    const std::size_t first_sphere_slot = i.prim_count - std::min(i.sphere_count, i.prim_count);
    for (std::size_t s = 0; s < std::min<std::size_t>(i.prim_count, scene.slot_prims.size()); ++s) {
      const std::int32_t k = scene.slot_prims[s];
      if (k < 0 || static_cast<std::uint32_t>(k) >= i.prim_count ||
          seen[static_cast<std::size_t>(k)])
        throw Error(fmt::format("{} upload: slot {} holds primitive {}, which is {}", backend, s, k,
                                k < 0 || static_cast<std::uint32_t>(k) >= i.prim_count
                                    ? fmt::format("not below prim_count {}", i.prim_count)
                                    : std::string("in an earlier slot too")));
      seen[static_cast<std::size_t>(k)] = true;
      if (s >= first_sphere_slot && static_cast<std::size_t>(k) != s)
        throw Error(
            fmt::format("{} upload: slot {} holds primitive {}, but each sphere must be "
                        "in the slot of its own id",
                        backend, s, k));
    }
  }
  within("tri_vertices (3 per primitive)", 3 * std::uint64_t{i.prim_count},
         scene.tri_vertices.size());
  // Entry by entry, without building the expected buffer (a fresh 48 bytes a primitive).
  for (std::size_t k = 0;
       k < std::min<std::size_t>(3 * std::size_t{i.prim_count}, scene.tri_vertices.size()); ++k) {
    const float4 want = tri_vertex(scene, k / 3, static_cast<int>(k % 3));
    if (std::memcmp(&want, &scene.tri_vertices[k], sizeof(float4)) != 0)
      throw Error(
          fmt::format("{} upload: tri_vertices entry {} is not corner {} of primitive "
                      "{} (slot {}; tri_vertices_of gives the buffer)",
                      backend, k, k % 3, scene.slot_prims[k / 3], k / 3));
  }
  within("spheres", i.sphere_count, scene.spheres.size());
  // The kernel finds a sphere from its primitive id alone (geom/primitive.h, prim_sphere_index):
  // triangles first, then sphere j as primitive prim_count - sphere_count + j.
  if (i.sphere_count > i.prim_count)
    throw Error(fmt::format("{} upload: the scene info counts {} spheres among {} primitives",
                            backend, i.sphere_count, i.prim_count));
  const std::size_t first_sphere = i.prim_count - i.sphere_count;
  for (std::size_t k = 0; k < std::min<std::size_t>(i.prim_count, scene.prims.size()); ++k) {
    const OctPrim& prim = scene.prims[k];
    const bool sphere = (prim.meta >> OCT_PRIM_KIND_SHIFT) == OCT_PRIM_SPHERE;
    const bool want_sphere = k >= first_sphere;
    if (sphere != want_sphere || (sphere && static_cast<std::size_t>(prim.v0) != k - first_sphere))
      throw Error(fmt::format(
          "{} upload: primitive {} is {}, but the spheres must be the last {} primitives, in "
          "the order of the spheres buffer",
          backend, k, sphere ? fmt::format("sphere {}", prim.v0) : std::string("a triangle"),
          i.sphere_count));
  }
  within("materials", i.material_count, scene.materials.size());
  within("linear_nodes", i.linear.node_count, scene.linear_nodes.size());
  within("leaf_matrix", std::uint64_t{i.leaf_matrix.rows} * i.leaf_matrix.columns,
         scene.leaf_matrix.size());
  if (i.layout == OCT_LAYOUT_HASH) {
    if (i.hash.slots == 0 || i.hash.bucket == 0)
      throw Error(fmt::format("{} upload: a hash layout needs slots and bucket above 0", backend));
    within("hash_nodes (slots x bucket)", std::uint64_t{i.hash.slots} * i.hash.bucket,
           scene.hash_nodes.size());
  }
  within("sparse_nodes", i.sparse.node_count, scene.sparse_nodes.size());
  if (i.sparse.ref_narrow > 2u)
    throw Error(fmt::format("{} upload: sparse ref_narrow is {}, not 0, 1 or 2", backend,
                            i.sparse.ref_narrow));
  within(i.sparse.ref_narrow == 0 ? "sparse_prims"
                                  : (i.sparse.ref_narrow == 1 ? "sparse_prims16" : "sparse_prims8"),
         i.sparse.prim_refs, sparse_ref_capacity(scene, i.sparse.ref_narrow));
  if (i.layout == OCT_LAYOUT_SPARSE) {
    check_sparse_links(scene, backend);
    // The walk enters a node only where the ray meets its content box, so a box that does not
    // hold what the node holds would drop hits: each must be the one sparse_bounds_of gives.
    if ((i.sparse.flags & ~OCT_SPARSE_FLAGS_ALL) != 0u)
      throw Error(fmt::format("{} upload: sparse flags {:#x} has bits outside {:#x}", backend,
                              i.sparse.flags, OCT_SPARSE_FLAGS_ALL));
    if ((i.sparse.flags & OCT_SPARSE_LEAF_CORNERS) != 0u) check_sparse_corners(scene, backend);
    if ((i.sparse.flags & OCT_SPARSE_CONTENT_BOXES) != 0u) {
      within("sparse_bounds", i.sparse.node_count, scene.sparse_bounds.size());
      const HostBuffer<OctSparseBounds> want = sparse_bounds_of(scene);
      for (std::uint32_t k = 0; k < i.sparse.node_count; ++k)
        if (want[k].lo != scene.sparse_bounds[k].lo || want[k].hi != scene.sparse_bounds[k].hi)
          throw Error(
              fmt::format("{} upload: sparse_bounds entry {} is not the content box of node {} "
                          "(sparse_bounds_of gives the buffer)",
                          backend, k, k));
    }
  }
}

FrameParams make_frame(const Camera& cam, const std::vector<PointLight>& lights,
                       const glm::vec3& background, std::uint32_t width, std::uint32_t height) {
  constexpr std::uint32_t kMaxSide = 1u << 15;
  if (width == 0 || width > kMaxSide)
    throw OptionError("--width", fmt::format("{} is outside 1..{}", width, kMaxSide));
  if (height == 0 || height > kMaxSide)
    throw OptionError("--height", fmt::format("{} is outside 1..{}", height, kMaxSide));
  if (!(cam.fov_deg > 0.0f && cam.fov_deg < 180.0f))
    throw OptionError("--fov", fmt::format("{} degrees is outside (0, 180)", cam.fov_deg));
  auto finite = [](const glm::vec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
  };
  if (!finite(cam.eye) || !finite(cam.target) || !finite(cam.up))
    throw OptionError("--eye/--target/--up", "camera vectors must be finite");
  const glm::vec3 view = cam.target - cam.eye;
  if (glm::length(view) == 0.0f) throw OptionError("--eye/--target", "eye and target coincide");
  const glm::vec3 forward = glm::normalize(view);
  const glm::vec3 side = glm::cross(forward, cam.up);
  if (!(glm::length(side) > 1e-6f * glm::length(cam.up)))
    throw OptionError("--up", "up is zero or parallel to the view direction");
  const glm::vec3 right = glm::normalize(side);
  const glm::vec3 up = glm::cross(right, forward);

  FrameParams fp;
  OctFrame& f = fp.frame;
  f.eye = f4(cam.eye);
  f.forward = f4(forward);
  f.right = f4(right);
  f.up = f4(up);
  f.background = f4(background);
  // In double, rounded once: tan is ill-conditioned near 90 degrees (condition x / (sin x cos x)),
  // so a float tan of a float angle was 25 ulps off at fov 179 (tests/test_camera_rays.cpp).
  const double tan_half = std::tan(static_cast<double>(cam.fov_deg) * std::numbers::pi / 360.0);
  f.scale_y = static_cast<float>(tan_half);
  f.scale_x = static_cast<float>(tan_half * width / height);
  f.width = width;
  f.height = height;
  f.first_row = 0;
  f.row_count = height;
  f.light_count = static_cast<std::uint32_t>(lights.size());
  f.max_bounces = kDefaultMaxBounces;
  f.min_weight = kDefaultMinWeight;
  apply_frame_accuracy(f, OffsetOptions{}, 1);
  for (const auto& l : lights) fp.lights.push_back(OctLight{f4(l.position), f4(l.color)});
  if (fp.lights.empty()) fp.lights.push_back(OctLight{});
  return fp;
}

}  // namespace octrace
