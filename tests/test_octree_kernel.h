// The shared kernel compiled into the octree tests as host C++ (as the TBB backend compiles it),
// so that the tests read the packed layouts through the device's own index, key and traversal
// rules rather than through a second implementation of them.
#pragma once

#include <vector>

#include "octrace/host_kernel.h"
#include "octrace/kernel_types.h"
#include "octrace/octree_layout.h"
#include "octrace/prepared_scene.h"
#include "octrace/scene.h"

namespace octrace::octree_test {

// The device buffers of a scene and a packed layout (packed by prepare_scene, as for any backend)
// and the globals struct pointing at them.
class HostKernelScene {
 public:
  HostKernelScene(const Scene& s, const PackedLayout& p, Traversal traversal = Traversal::Bfs)
      : data_(prepare_scene(s, p, OCT_FEATURE_TRIANGLES | OCT_FEATURE_SPHERES)), lights_(1) {
    data_.info.traversal = static_cast<std::uint32_t>(traversal);
#define OCT_X_TEST_BIND(type, name) kg_.name = data_.name.data();
    OCT_SCENE_BUFFERS(OCT_X_TEST_BIND)
#undef OCT_X_TEST_BIND
    kg_.lights = lights_.data();
    kg_.info = data_.info;
  }
  HostKernelScene(const HostKernelScene&) = delete;
  HostKernelScene& operator=(const HostKernelScene&) = delete;

  const OctKernelGlobals* kg() const { return &kg_; }

 private:
  PreparedScene data_;
  std::vector<OctLight> lights_;
  OctKernelGlobals kg_{};
};

}  // namespace octrace::octree_test
