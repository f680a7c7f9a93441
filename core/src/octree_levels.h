// The octree build's result before it is written out (core/src/octree_build.cpp): the nodes of
// each level in breadth-first order and the leaf lists, shared by the two writers of it, the
// canonical tree (build_octree) and the sparse layout packed straight from the levels
// (build_sparse_layout, core/src/layouts/sparse_layout.cpp). Private to core/src.
#pragma once

#include <cstdint>
#include <functional>
#include <glm/glm.hpp>
#include <memory_resource>
#include <vector>

#include "fresh_memory.h"
#include "octrace/octree.h"

namespace octrace {

// A node while the tree is built: its cube and key, its range of its level's primitive list,
// and, once its level is classified, what it becomes.
struct LevelNode {
  glm::vec3 centre{0.0f};
  float half = 0.0f;
  std::uint32_t key = 1;
  std::uint32_t begin = 0, count = 0;
  std::int32_t kind = OCT_NODE_EMPTY_LEAF;
  std::uint32_t first_child = 0;  // internal nodes: index of child 0 in the next level
  // The node cannot be split (it is at the depth limit or small enough), so its level keeps its
  // list as bare ids, not as PrimRefs: begin indexes the level's ids.
  bool by_id = false;
};

// The tree as build_levels leaves it: the nodes of each level in breadth-first order, and the
// leaf lists in the same order (each level's leaves after the levels above).
struct Levels {
  Levels(std::pmr::memory_resource* memory, std::size_t prims) : leaf_prims(memory, 4 * prims) {}
  std::vector<std::pmr::vector<LevelNode>> nodes;
  ScratchArray<std::uint32_t> leaf_prims;
};

// What build_octree_levels hands to its writer besides the levels: the tree's frame and how the
// build ran.
struct LevelsFrame {
  glm::vec3 origin{0.0f}, centre{0.0f};
  float half = 0.0f;
  bool parallel = false;
  int threads = 1;  // CanonicalOctree::build_threads
};

// Builds the levels of a scene with at least one primitive (params validated by the caller) and
// calls write(levels, frame) while their memory lives.
void build_octree_levels(const Scene& scene, const OctreeParams& params,
                         const OctreeBuildOptions& options,
                         const std::function<void(const Levels&, const LevelsFrame&)>& write);

}  // namespace octrace
