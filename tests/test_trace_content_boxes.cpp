// The sparse layout's content boxes (core/kernel/octree/sparse/format.h, OctSparseBounds;
// core/src/layouts/sparse_bounds.cpp): every node's box, decoded with the kernel's own function,
// holds what the node holds inside its cube (a leaf's primitives, an internal node's children's
// boxes); the upload refuses a box that is not the one computed from the scene; and the walk that
// tests them gives every ray the hit it gets without them, bit for bit, while visiting fewer
// nodes on a mesh (so the test fails if the boxes stop culling as well as if they drop a hit).
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <string>
#include <vector>

#include "backend_or_skip.h"
#include "octrace/error.h"
#include "octrace/host_kernel.h"
#include "octrace/pipeline.h"
#include "octrace/reference.h"
#include "octrace/registry.h"
#include "octrace/scenes.h"

namespace octrace {
namespace {

PreparedRun sparse_run(const Scene& s, int depth = 7, int per_leaf = 12) {
  PipelineOptions o;
  o.layout = Layout::Sparse;
  o.traversal = Traversal::Ordered;
  o.octree.max_depth = depth;
  o.octree.max_prims_per_leaf = per_leaf;
  return prepare_run(s, o);
}

struct Box {
  double lo[3], hi[3];
};

Box decoded(const OctSparseBounds& b, const float4& cube) {
  const float c[3] = {cube.x, cube.y, cube.z};
  Box out{};
  for (int a = 0; a < 3; ++a) {
    out.lo[a] = sparse_bound_at(c[a], cube.w, (b.lo >> (8 * a)) & 0xffu);
    out.hi[a] = sparse_bound_at(c[a], cube.w, (b.hi >> (8 * a)) & 0xffu);
  }
  return out;
}

// Walks the tree from the root cube, as the kernel derives each child's; checks each box against
// its primitives (leaf) or its children's boxes (internal). Returns the leaves checked.
std::size_t expect_boxes_hold(const Scene& scene, const PreparedScene& p) {
  const OctSceneInfo& info = p.info;
  const double origin[3] = {info.root_origin.x, info.root_origin.y, info.root_origin.z};
  const std::size_t triangles = scene.triangles.size();
  std::vector<float4> cube(info.sparse.node_count, info.root_box);
  std::size_t leaves = 0, failures = 0;
  for (std::uint32_t k = 0; k < info.sparse.node_count; ++k) {
    const OctSparseNode& n = p.sparse_nodes[k];
    const Box box = decoded(p.sparse_bounds[k], cube[k]);
    const double c[3] = {cube[k].x, cube[k].y, cube[k].z}, h = cube[k].w;
    const auto holds = [&](const double* lo, const double* hi, const std::string& what) {
      for (int a = 0; a < 3; ++a) {
        const double l = std::max(lo[a], c[a] - h), u = std::min(hi[a], c[a] + h);
        if (l > u) return;  // outside the cube: nothing the box must hold
        if ((box.lo[a] > l || box.hi[a] < u) && ++failures <= 5)
          ADD_FAILURE() << "node " << k << " axis " << a << ": box [" << box.lo[a] << ", "
                        << box.hi[a] << "] does not hold " << what << " [" << l << ", " << u << "]";
      }
    };
    if (n.meta & OCT_SPARSE_LEAF_BIT) {
      ++leaves;
      for (std::uint32_t i = 0; i < (n.meta & ~OCT_SPARSE_LEAF_BIT); ++i) {
        // A reference is a slot; the scene knows the primitive in it.
        const auto id = static_cast<std::size_t>(p.slot_prims[static_cast<std::size_t>(
            sparse_ref_at(p, p.info.sparse.ref_narrow, n.first + i))]);
        double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
        if (id < triangles) {
          for (std::uint32_t v : scene.triangles[id].v)
            for (int a = 0; a < 3; ++a) {
              lo[a] = std::min(lo[a], static_cast<double>(scene.vertices[v][a]) - origin[a]);
              hi[a] = std::max(hi[a], static_cast<double>(scene.vertices[v][a]) - origin[a]);
            }
        } else {
          const Sphere& sp = scene.spheres[id - triangles];
          for (int a = 0; a < 3; ++a) {
            lo[a] = static_cast<double>(sp.centre[a]) - origin[a] - std::fabs(sp.radius);
            hi[a] = static_cast<double>(sp.centre[a]) - origin[a] + std::fabs(sp.radius);
          }
        }
        holds(lo, hi, "primitive " + std::to_string(id));
      }
    } else {
      std::uint32_t child = n.first;
      for (std::uint32_t o = 0; o < 8u; ++o) {
        if (((n.meta >> o) & 1u) == 0u) continue;
        cube[child] = sparse_child_box(cube[k], o);
        const Box cb = decoded(p.sparse_bounds[child], cube[child]);
        holds(cb.lo, cb.hi, "child " + std::to_string(child));
        ++child;
      }
    }
  }
  EXPECT_EQ(failures, 0u);
  return leaves;
}

TEST(SparseContentBoxes, HoldWhatEachNodeHolds) {
  for (const char* spec : {"builtin:default", "builtin:sphere:3", "builtin:points:4000"}) {
    SCOPED_TRACE(spec);
    const Scene s = load_scene(spec);
    PreparedRun run = sparse_run(s);
    run.prepared.sparse_bounds = sparse_bounds_of(run.prepared);  // the cloud's too
    EXPECT_GT(expect_boxes_hold(s, run.prepared), 10u);
  }
  // Far from the world origin (a tree origin near the scene) and at the depth limit.
  Scene far = load_scene("builtin:sphere:3");
  for (glm::vec3& v : far.vertices) v += glm::vec3(3.0e4f, -1.5e4f, 7.0e3f);
  SCOPED_TRACE("far sphere");
  EXPECT_GT(expect_boxes_hold(far, sparse_run(far, 10, 1).prepared), 10u);
}

// Scenes with triangles get the boxes (a mesh's leaves hold a patch of surface, and most rays that
// enter a leaf near it miss it); point clouds do not (measured: the test cost more than it culled
// there), and the walk ignores their sparse_bounds.
// The layout's bytes count the boxes only where they are built.
TEST(SparseContentBoxes, UsedForScenesWithTriangles) {
  for (const char* spec : {"builtin:sphere:3", "builtin:default", "builtin:points:4000"}) {
    SCOPED_TRACE(spec);
    const PreparedScene p = sparse_run(load_scene(spec)).prepared;
    const bool cloud = std::string(spec).find("points") != std::string::npos;
    EXPECT_EQ(p.info.sparse.flags & OCT_SPARSE_CONTENT_BOXES,
              cloud ? 0u : OCT_SPARSE_CONTENT_BOXES);
    // The references at their width (octree/sparse/format.h).
    const std::uint32_t narrow = p.info.sparse.ref_narrow;
    EXPECT_EQ(sparse_ref_capacity(p, narrow), p.info.sparse.prim_refs);
    EXPECT_EQ(p.layout_stats.bytes, std::uint64_t{p.info.sparse.node_count} * (cloud ? 8 : 16) +
                                        std::uint64_t{p.info.sparse.prim_refs} * (4u >> narrow));
  }
}

TEST(SparseContentBoxes, UploadRefusesABoxThatDoesNotMatch) {
  PreparedRun run = sparse_run(load_scene("builtin:sphere:3"));
  PreparedScene& p = run.prepared;
  EXPECT_NO_THROW(check_prepared_scene(p, "test"));
  std::uint32_t leaf = 0;
  while ((p.sparse_nodes[leaf].meta & OCT_SPARSE_LEAF_BIT) == 0u) ++leaf;
  p.sparse_bounds[leaf].hi = 0;  // every upper bound on the cube's lower face
  try {
    check_prepared_scene(p, "test");
    FAIL() << "a box that drops the leaf's primitives was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("sparse_bounds entry " + std::to_string(leaf)),
              std::string::npos)
        << e.what();
  }
  p.sparse_bounds[leaf] = sparse_bounds_of(p)[leaf];
  p.info.sparse.flags |= 4u;  // no such flag
  EXPECT_THROW(check_prepared_scene(p, "test"), Error);
}

std::vector<OctHit> trace(const PreparedScene& p, const std::vector<OctRay>& rays,
                          Backend* backend = nullptr) {
  std::unique_ptr<Backend> tbb;
  if (backend == nullptr) backend = (tbb = create_backend("tbb")).get();
  auto ds = backend->upload(p);
  std::vector<OctHit> hits;
  backend->trace(*ds, rays, hits);
  return hits;
}

// The same rays with the boxes and without (OCT_SPARSE_CONTENT_BOXES cleared): the same primitive,
// t and flags for every ray, never more nodes visited, and fewer in all.
TEST(SparseContentBoxes, SameHitsFewerNodes) {
  for (const char* spec : {"builtin:sphere:3", "builtin:default"}) {
    SCOPED_TRACE(spec);
    const Scene s = load_scene(spec);
    PreparedRun run = sparse_run(s);
    const FrameParams frame = make_frame(*s.camera, s.lights, s.background, 97, 61);
    const std::vector<OctRay> rays = camera_rays(frame);
    run.prepared.info.sparse.flags |= OCT_SPARSE_CONTENT_BOXES;
    const std::vector<OctHit> with = trace(run.prepared, rays);
    run.prepared.info.sparse.flags &= ~OCT_SPARSE_CONTENT_BOXES;
    const std::vector<OctHit> without = trace(run.prepared, rays);
    ASSERT_EQ(with.size(), rays.size());
    ASSERT_EQ(without.size(), rays.size());
    std::uint64_t nodes_with = 0, nodes_without = 0;
    std::size_t differing = 0, hits = 0;
    for (std::size_t i = 0; i < rays.size(); ++i) {
      hits += with[i].prim >= 0;
      nodes_with += with[i].nodes_visited;
      nodes_without += without[i].nodes_visited;
      const bool same =
          with[i].prim == without[i].prim &&
          std::bit_cast<std::uint32_t>(with[i].t) == std::bit_cast<std::uint32_t>(without[i].t) &&
          with[i].flags == without[i].flags;
      if ((!same || with[i].nodes_visited > without[i].nodes_visited) && ++differing <= 5)
        ADD_FAILURE() << "ray " << i << ": with boxes prim " << with[i].prim << " t " << with[i].t
                      << " nodes " << with[i].nodes_visited << ", without prim " << without[i].prim
                      << " t " << without[i].t << " nodes " << without[i].nodes_visited;
    }
    EXPECT_EQ(differing, 0u);
    EXPECT_GT(hits, rays.size() / 8) << "the scene is barely hit; the test would prove little";
    EXPECT_LT(nodes_with, nodes_without) << "the boxes culled nothing";
  }
}

// Every backend runs the same walk (the shared kernel): OpenCL visits the very nodes TBB visits,
// boxes included, ray by ray (CUDA's own conformance run compares its hits; this needs a device
// only for OpenCL, and skips with the reason without one).
TEST(SparseContentBoxes, OpenclWalksTheNodesTbbWalks) {
  std::unique_ptr<Backend> opencl;
  OCT_BACKEND_OR_SKIP(opencl, "opencl");
  const Scene s = load_scene("builtin:sphere:3");
  const PreparedRun run = sparse_run(s);
  ASSERT_NE(run.prepared.info.sparse.flags & OCT_SPARSE_CONTENT_BOXES, 0u);
  const FrameParams frame = make_frame(*s.camera, s.lights, s.background, 97, 61);
  const std::vector<OctRay> rays = camera_rays(frame);
  const std::vector<OctHit> tbb = trace(run.prepared, rays);
  const std::vector<OctHit> ocl = trace(run.prepared, rays, opencl.get());
  ASSERT_EQ(ocl.size(), tbb.size());
  std::size_t differing = 0;
  for (std::size_t i = 0; i < tbb.size(); ++i)
    if ((tbb[i].prim != ocl[i].prim || tbb[i].nodes_visited != ocl[i].nodes_visited) &&
        ++differing <= 5)
      ADD_FAILURE() << "ray " << i << ": TBB prim " << tbb[i].prim << " nodes "
                    << tbb[i].nodes_visited << ", OpenCL prim " << ocl[i].prim << " nodes "
                    << ocl[i].nodes_visited;
  EXPECT_EQ(differing, 0u);
}

}  // namespace
}  // namespace octrace
