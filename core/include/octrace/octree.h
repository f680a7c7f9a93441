// The canonical octree (thesis section 3.3.1), built once on the host; every layout is a
// conversion of it (octree_layout.h).
#pragma once

#include <cstdint>
#include <glm/glm.hpp>
#include <span>
#include <vector>

#include "octrace/kernel_types.h"
#include "octrace/scene.h"

namespace octrace {

struct OctreeParams {
  int max_depth = 6;           // root is depth 0
  int max_prims_per_leaf = 8;  // a node with more is split, above max_depth
};

// A node's cube is centre +- half in float, relative to CanonicalOctree::origin: the kernel
// subtracts the origin from each ray's origin once and tests the cubes in that frame
// (core/kernel/octree/cell_ray.h), so the cells of a scene far from the world origin are as fine
// and as tight as those of the same scene in place.
struct OctreeNode {
  glm::vec3 centre{0.0f};
  float half = 0.0f;
  std::int32_t kind = OCT_NODE_EMPTY_LEAF;  // OCT_NODE_LEAF, _EMPTY_LEAF or _INTERNAL
  std::int32_t level = 0;
  std::uint32_t key = 1;                                        // Morton key, root 1
  std::int32_t children[8] = {-1, -1, -1, -1, -1, -1, -1, -1};  // indices into nodes, internal only
  std::uint32_t first_prim = 0;  // range in CanonicalOctree::leaf_prims, leaves only
  std::uint32_t prim_count = 0;
};

struct CanonicalOctree {
  OctreeParams params;
  // Where the cells' coordinates start (octree_cells.cpp, tree_origin): zero for a scene near the
  // world origin, a float near the scene's centre otherwise. centre and every node's centre are
  // relative to it; a point p of the scene lies in a cell when p - origin does.
  glm::vec3 origin{0.0f};
  glm::vec3 centre{0.0f};
  float half = 0.0f;
  std::vector<OctreeNode> nodes;          // nodes[0] is the root; children after parents
  std::vector<std::uint32_t> leaf_prims;  // concatenated leaf lists, ascending ids per leaf
  int depth = 0;                          // deepest level present
  std::uint64_t leaves = 0, empty_leaves = 0, internal = 0;
  std::uint32_t max_leaf_prims = 0;  // longest leaf list
  int build_threads = 1;             // threads the build could use (1: it ran serially)
};

// How build_octree runs. The tree is the same in every mode and at every thread count (the build
// is deterministic by construction, and tests/test_octree_build_parallel.cpp checks it); the mode
// only chooses whether the work is spread over TBB's threads.
enum class OctreeBuildMode {
  Auto,      // parallel for scenes large enough to gain from it, when TBB has several threads
  Serial,    // on the calling thread only
  Parallel,  // on the calling thread's TBB arena (tbb::global_control limits it)
};

// Auto: the builder's exact triangle-box tests run four at a time where the CPU has AVX2 (an
// x86-64 build with GCC or Clang), two at a time elsewhere; Baseline: two at a time everywhere.
// The trees are the same (tests/test_octree_exact.cpp).
enum class OctreeBuildIsa { Auto, Baseline };

struct OctreeBuildOptions {
  OctreeBuildMode mode = OctreeBuildMode::Auto;
  OctreeBuildIsa isa = OctreeBuildIsa::Auto;
  // The triangles' slots (core/kernel/base/buffer_list.h): entry s is the triangle in slot s, and
  // the tree's leaf lists name slots (the tree is the one built from the scene with its triangles
  // in that order). Empty: slot s holds triangle s. Throws Error if it is not a permutation of the
  // scene's triangles. The spheres are always the last slots, in order.
  std::span<const std::uint32_t> triangle_slots;
};

// Throws OptionError("--max-depth" / "--max-prims-per-leaf") for values outside what the layouts
// support: depth 0..OCT_MORTON_MAX_DEPTH (the 32-bit Morton key), prims per leaf >= 1.
void validate_octree_params(const OctreeParams& p);

// Builds the tree: a bounding cube around the scene, split while a node holds more than
// max_prims_per_leaf primitives and is above max_depth; a primitive goes to every child it
// overlaps (Akenine-Moller triangle-box test, sphere-box test).
CanonicalOctree build_octree(const Scene& scene, const OctreeParams& params,
                             const OctreeBuildOptions& options = {});

// The exact float cube the kernel tests for a node with this centre and half-size. Child c of a
// node gets centre + (+-half/2 per octant bit) and half/2.
glm::vec3 octree_child_centre(const glm::vec3& centre, float half, int octant);

// Conservative overlap tests used by the builder, exposed for the invariant tests.
bool triangle_box_overlap(const glm::vec3& centre, float half, const glm::vec3& a,
                          const glm::vec3& b, const glm::vec3& c);
bool sphere_box_overlap(const glm::vec3& centre, float half, const glm::vec3& sc, float r);

}  // namespace octrace
