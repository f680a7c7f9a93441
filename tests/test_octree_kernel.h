// The shared kernel compiled into the octree tests as host C++ (as the TBB backend compiles it),
// so that the tests read the packed layouts through the device's own index, key and traversal
// rules rather than through a second implementation of them.
#pragma once

#include <vector>

#include "octrace/kernel_types.h"
#include "octrace/octree_layout.h"
#include "octrace/scene.h"

#include "kernel/kernel_globals.h"
#define oct_fetch(kg, buffer, index) ((kg)->buffer[(index)])
#include "kernel/math.h"
#include "kernel/ray.h"
#include "kernel/intersect_box.h"
#include "kernel/intersect_triangle.h"
#include "kernel/intersect_sphere.h"
#include "kernel/primitives.h"
#include "kernel/layout_linear.h"
#include "kernel/layout_hash.h"
#include "kernel/layout.h"
#include "kernel/traverse_exhaustive.h"
#include "kernel/traverse_bfs.h"
#include "kernel/trace.h"

namespace octrace::octree_test {

// The device buffers of a scene and a packed layout, and the globals struct pointing at them.
// Every buffer has at least one element, as the backends require.
class HostKernelScene {
 public:
  HostKernelScene(const Scene& s, const PackedLayout& p)
      : nodes_(p.nodes), leaf_prims_(p.leaf_prims) {
    for (const glm::vec3& v : s.vertices) vertices_.push_back(float4{v.x, v.y, v.z, 0.0f});
    for (const Sphere& sp : s.spheres)
      spheres_.push_back(float4{sp.centre.x, sp.centre.y, sp.centre.z, sp.radius});
    for (const Triangle& t : s.triangles)
      prims_.push_back(OctPrim{static_cast<std::int32_t>(t.v[0]), static_cast<std::int32_t>(t.v[1]),
                               static_cast<std::int32_t>(t.v[2]),
                               OCT_PRIM_TRIANGLE << OCT_PRIM_KIND_SHIFT});
    for (std::size_t i = 0; i < s.spheres.size(); ++i)
      prims_.push_back(
          OctPrim{static_cast<std::int32_t>(i), -1, -1, OCT_PRIM_SPHERE << OCT_PRIM_KIND_SHIFT});
    OctSceneInfo& info = kg_.info;
    info = OctSceneInfo{};
    info.root_box = p.root_box;
    info.prim_count = static_cast<std::uint32_t>(prims_.size());
    info.vertex_count = static_cast<std::uint32_t>(vertices_.size());
    info.sphere_count = static_cast<std::uint32_t>(spheres_.size());
    info.material_count = 1;
    info.node_count = static_cast<std::uint32_t>(p.nodes.size());
    info.hash_slots = p.hash_slots;
    info.hash_bucket = p.hash_bucket;
    info.leaf_count = p.leaf_count;
    info.leaf_rows = p.leaf_rows;
    info.layout = static_cast<std::uint32_t>(p.layout);
    info.traversal = OCT_TRAVERSAL_BFS;
    info.features = OCT_FEATURE_TRIANGLES | OCT_FEATURE_SPHERES;
    info.max_depth = static_cast<std::uint32_t>(p.max_depth);
    pad(vertices_);
    pad(spheres_);
    pad(prims_);
    pad(nodes_);
    pad(leaf_prims_);
    materials_.resize(1);
    lights_.resize(1);
    kg_.vertices = vertices_.data();
    kg_.spheres = spheres_.data();
    kg_.prims = prims_.data();
    kg_.materials = materials_.data();
    kg_.nodes = nodes_.data();
    kg_.leaf_prims = leaf_prims_.data();
    kg_.lights = lights_.data();
  }
  HostKernelScene(const HostKernelScene&) = delete;
  HostKernelScene& operator=(const HostKernelScene&) = delete;

  const OctKernelGlobals* kg() const { return &kg_; }

 private:
  template <class T>
  static void pad(std::vector<T>& v) {
    if (v.empty()) v.push_back(T{});
  }
  std::vector<float4> vertices_, spheres_;
  std::vector<OctPrim> prims_;
  std::vector<OctMaterial> materials_;
  std::vector<OctNode> nodes_;
  std::vector<std::int32_t> leaf_prims_;
  std::vector<OctLight> lights_;
  OctKernelGlobals kg_{};
};

}  // namespace octrace::octree_test
