#include "octrace/pipeline.h"

#include <fmt/format.h>

#include <chrono>
#include <utility>
#include <vector>

#include "octrace/error.h"
#include "triangle_slots.h"

namespace octrace {

PreparedRun prepare_run(const Scene& scene, const PipelineOptions& opts) {
  validate_octree_params(opts.octree);
  // The loaders validate what they read; a scene built in code may not have been, and the builder
  // assumes finite coordinates and indices in range (docs/decisions.md, garbage input).
  scene.validate();
  const auto t0 = std::chrono::steady_clock::now();
  // The builders read the triangles in slot order, so the tree's leaf references are slots.
  std::vector<std::uint32_t> slots;
  const bool morton =
      opts.slots == SlotOrder::Morton ||
      (opts.slots == SlotOrder::Auto && scene.triangles.size() >= kMortonSlotsMinTriangles);
  if (morton && scene.triangles.size() > 1) slots = morton_triangle_slots(scene);
  OctreeBuildOptions build;
  build.triangle_slots = slots;
  CanonicalOctree tree;  // freed after the clock stops, as the buffers it came from
  PackedLayout packed;
  int build_threads = 1;
  std::chrono::steady_clock::time_point t1;
  if (opts.layout == Layout::Exhaustive) {
    // No structure to traverse; a depth-0 tree still supplies the root cube.
    OctreeParams flat = opts.octree;
    flat.max_depth = 0;
    tree = build_octree(scene, flat, build);
    t1 = std::chrono::steady_clock::now();
    packed = pack_layout(tree, opts.layout, opts.limits);
    build_threads = tree.build_threads;
  } else {
    if (!traversal_supports(opts.layout, opts.traversal))
      throw OptionError("--traversal",
                        fmt::format("the {} layout cannot be walked by the {} traversal (its nodes "
                                    "store no cube to re-read from a queue); use --traversal "
                                    "ordered",
                                    layout_name(opts.layout), traversal_name(opts.traversal)));
    if (opts.layout == Layout::Sparse) {
      // The tree and its packing in one pass (the same bytes as pack_layout's): octree_ms then
      // includes the packing.
      packed = build_sparse_layout(scene, opts.octree, opts.limits, build, &build_threads);
      t1 = std::chrono::steady_clock::now();
    } else {
      tree = build_octree(scene, opts.octree, build);
      if (opts.traversal == Traversal::Bfs && !bfs_queue_fits(tree.depth))
        throw OptionError(
            "--max-depth",
            fmt::format("a tree of depth {} can overflow the bfs queue; use a smaller depth",
                        tree.depth));
      t1 = std::chrono::steady_clock::now();
      packed = pack_layout(tree, opts.layout, opts.limits);
      build_threads = tree.build_threads;
    }
  }
  PreparedRun run;
  run.prepared =
      prepare_scene(scene, std::move(packed),
                    opts.features.value_or(scene.features()) | accuracy_bits(opts.accuracy), slots);
  run.prepared.info.traversal = static_cast<std::uint32_t>(opts.traversal);
  if (opts.leaf_corners) add_sparse_corners(run.prepared);
  const auto t2 = std::chrono::steady_clock::now();
  run.octree_ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
  run.layout_ms = std::chrono::duration<double, std::milli>(t2 - t1).count();
  run.build_ms = std::chrono::duration<double, std::milli>(t2 - t0).count();
  run.build_threads = build_threads;
  return run;
}

}  // namespace octrace
