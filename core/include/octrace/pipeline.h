// The host pipeline shared by the command line, tests and benchmarks: scene -> canonical octree ->
// layout -> prepared device buffers, with the build timed.
#pragma once

#include <cstdint>
#include <optional>

#include "octrace/accuracy.h"
#include "octrace/octree.h"
#include "octrace/octree_layout.h"
#include "octrace/prepared_scene.h"
#include "octrace/scene.h"

namespace octrace {

struct PipelineOptions {
  // The fastest and smallest pairing (docs/benchmarks.md); the thesis's are hash or linear with
  // bfs.
  Layout layout = Layout::Sparse;
  Traversal traversal = Traversal::Ordered;
  OctreeParams octree;
  LayoutLimits limits;
  std::optional<std::uint32_t> features;  // overrides scene.features() (tests)
  AccuracyOptions accuracy;               // its OCT_ACCURACY_* bits join the feature mask
  // The triangles in their slots (core/kernel/base/buffer_list.h) in the Morton order of their
  // centroids, which the walk reads faster; false: in id order. Hits report primitive ids either
  // way, and are the same.
  bool morton_slots = true;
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
