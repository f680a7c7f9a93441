// The host pipeline shared by the command line, tests and benchmarks: scene -> canonical octree ->
// layout -> prepared device buffers, with the build timed.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>

#include "octrace/accuracy.h"
#include "octrace/octree.h"
#include "octrace/octree_layout.h"
#include "octrace/prepared_scene.h"
#include "octrace/scene.h"

namespace octrace {

// Morton: the Morton order of the triangles' centroids, which the walk reads faster once the
// corners outgrow the caches (docs/decisions.md: the bunny's and the horse's traces 6-8% faster,
// the teapot's unchanged and its build 15% slower). Auto: Morton for scenes of at least
// kMortonSlotsMinTriangles triangles, else Id. Id: triangle k in slot k.
enum class SlotOrder { Auto, Morton, Id };
// 16384 triangles: 768 KiB of tri_vertices, the size of a core's L2 cache on common x86 CPUs.
inline constexpr std::size_t kMortonSlotsMinTriangles = 16384;

struct PipelineOptions {
  // The fastest and smallest pairing (docs/benchmarks.md); the thesis's are hash or linear with
  // bfs.
  Layout layout = Layout::Sparse;
  Traversal traversal = Traversal::Ordered;
  OctreeParams octree;
  LayoutLimits limits;
  std::optional<std::uint32_t> features;  // overrides scene.features() (tests)
  AccuracyOptions accuracy;               // its OCT_ACCURACY_* bits join the feature mask
  // The order of the triangles in their slots (core/kernel/base/buffer_list.h). Hits report
  // primitive ids in every order, and are the same.
  SlotOrder slots = SlotOrder::Auto;
  // The sparse layout's leaf corners (core/kernel/octree/sparse/format.h, sparse_corners), for
  // scenes of triangles only: 36 bytes per leaf reference, a copy of the corners in leaf order
  // from which the packets of TBB and of OpenCL on a CPU device test eight triangles of a leaf at
  // once for one ray (docs/decisions.md, leaf corners). Off: every leaf is tested through
  // tri_vertices, with the same hits. A backend that reads none (Backend::reads_leaf_corners)
  // never uploads them, and the library builds none for it.
  bool leaf_corners = true;
};

struct PreparedRun {
  PreparedScene prepared;
  double build_ms = 0.0;  // octree build plus layout conversion (octree_ms + layout_ms)
  // build_octree; for the sparse layout, build_sparse_layout (the build and the packing in one)
  double octree_ms = 0.0;
  // pack_layout (except for sparse) and prepare_scene: the layout and the device buffers
  double layout_ms = 0.0;
  int build_threads = 1;  // threads the octree build could use (CanonicalOctree::build_threads)
};

// Validates the scene (Scene::validate: InputError for NaN or Inf coordinates and indices out of
// range) and the parameters (OptionError naming the option), builds and packs. The exhaustive
// layout builds no tree. A BFS traversal over a tree deeper than its queue allows is refused.
PreparedRun prepare_run(const Scene& scene, const PipelineOptions& opts);

}  // namespace octrace
