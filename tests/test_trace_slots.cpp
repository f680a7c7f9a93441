// Triangles in Morton slots (core/src/triangle_slots.h, core/kernel/base/buffer_list.h): the
// layouts' leaf references and tri_vertices are in slot order, slot_prims names each slot's
// primitive, and hits are recorded by primitive id. The Morton order (SlotOrder::Morton, which
// the default, Auto, picks for scenes of kMortonSlotsMinTriangles triangles or more) must give
// every ray exactly the hit, t, flags and node count of the id order (SlotOrder::Id) on every
// layout and in both of TBB's walks (packets and ray by ray), ties included: two coplanar
// triangles whose slots are in the opposite order of their ids must still resolve to the lower
// id. The upload refuses a slot table that is not a permutation with the spheres in place.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <numeric>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "backend_or_skip.h"
#include "octrace/error.h"
#include "octrace/pipeline.h"
#include "octrace/reference.h"
#include "octrace/registry.h"
#include "octrace/scenes.h"
#include "trace_on.h"

namespace octrace {
namespace {

PreparedScene prepared(const Scene& s, SlotOrder slots, Layout layout = Layout::Sparse,
                       Traversal traversal = Traversal::Ordered) {
  PipelineOptions o;
  o.layout = layout;
  o.traversal = traversal;
  o.slots = slots;
  return prepare_run(s, o).prepared;
}

PreparedScene prepared(const Scene& s, bool morton, Layout layout = Layout::Sparse,
                       Traversal traversal = Traversal::Ordered) {
  return prepared(s, morton ? SlotOrder::Morton : SlotOrder::Id, layout, traversal);
}

bool identity(const PreparedScene& p) {
  for (std::size_t s = 0; s < p.info.prim_count; ++s)
    if (p.slot_prims[s] != static_cast<std::int32_t>(s)) return false;
  return true;
}

// Two triangles on the plane z = 0 where both cover the square [0.2, 0.4]^2: triangle 0 large,
// its centroid far along x, triangle 1 small near the origin, so its Morton code is the lower and
// it takes slot 0. Over the square every ray hits both at the same t.
Scene coplanar_pair() {
  Scene s;
  s.source = "coplanar pair";
  s.materials.push_back(Material{});
  s.vertices = {{-1.0f, -1.0f, 0.0f}, {9.0f, -1.0f, 0.0f}, {-1.0f, 9.0f, 0.0f},
                {0.1f, 0.1f, 0.0f},   {0.6f, 0.1f, 0.0f},  {0.1f, 0.6f, 0.0f}};
  s.triangles = {Triangle{{0, 1, 2}, 0}, Triangle{{3, 4, 5}, 0}};
  return s;
}

std::vector<OctRay> down_rays(float lo, float hi, int n) {
  std::vector<OctRay> rays;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const float x = lo + (hi - lo) * (static_cast<float>(i) + 0.5f) / static_cast<float>(n);
      const float y = lo + (hi - lo) * (static_cast<float>(j) + 0.5f) / static_cast<float>(n);
      rays.push_back(OctRay{float4{x, y, 1.0f, 0.0f}, float4{0.0f, 0.0f, -1.0f, INFINITY}});
    }
  return rays;
}

std::vector<OctHit> trace(Backend& backend, const PreparedScene& p,
                          const std::vector<OctRay>& rays) {
  return test::trace_on(backend, p, rays);
}

// Bit for bit; returns the rays that hit.
std::size_t expect_same(const std::vector<OctHit>& a, const std::vector<OctHit>& b,
                        const std::string& what) {
  EXPECT_EQ(a.size(), b.size()) << what;
  std::size_t differing = 0, hits = 0;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) {
    hits += a[i].prim >= 0;
    const bool same =
        a[i].prim == b[i].prim &&
        std::bit_cast<std::uint32_t>(a[i].t) == std::bit_cast<std::uint32_t>(b[i].t) &&
        a[i].flags == b[i].flags && a[i].nodes_visited == b[i].nodes_visited;
    if (!same && ++differing <= 5)
      ADD_FAILURE() << what << " ray " << i << ": Morton slots prim " << a[i].prim << " t "
                    << a[i].t << " nodes " << a[i].nodes_visited << ", id order prim " << b[i].prim
                    << " t " << b[i].t << " nodes " << b[i].nodes_visited;
  }
  EXPECT_EQ(differing, 0u) << what;
  return hits;
}

TEST(TriangleSlots, APermutationWithTheSpheresInTheirOwnSlots) {
  const Scene s = load_scene("builtin:default");
  ASSERT_GT(s.triangles.size(), 1u);
  ASSERT_FALSE(s.spheres.empty());
  const PreparedScene p = prepared(s, true);
  ASSERT_EQ(p.slot_prims.size(), s.prim_count());
  std::vector<bool> seen(s.prim_count(), false);
  for (std::size_t k = 0; k < s.prim_count(); ++k) {
    const auto prim = static_cast<std::size_t>(p.slot_prims[k]);
    ASSERT_LT(prim, s.prim_count());
    EXPECT_FALSE(seen[prim]) << "primitive " << prim << " in two slots";
    seen[prim] = true;
    if (k >= s.triangles.size()) EXPECT_EQ(prim, k) << "a sphere left its slot";
  }
  EXPECT_FALSE(identity(p)) << "the default scene's triangles stayed in id order";
  EXPECT_TRUE(identity(prepared(s, false)));
  EXPECT_NO_THROW(check_prepared_scene(p, "test"));
}

// A grid of small triangles with shuffled ids: consecutive slots lie next to each other, which
// the id order does not. The grid has kMortonSlotsMinTriangles triangles, so Auto sorts it; a
// scene of one triangle fewer keeps the id order.
TEST(TriangleSlots, NeighboursShareNearbySlots) {
  Scene s;
  s.materials.push_back(Material{});
  const int n = 128;
  static_assert(128 * 128 == kMortonSlotsMinTriangles);
  std::vector<glm::vec3> centres;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) centres.emplace_back(i, j, 0.0f);
  std::mt19937 rng(7);
  std::shuffle(centres.begin(), centres.end(), rng);
  for (const glm::vec3& c : centres) {
    const auto v = static_cast<std::uint32_t>(s.vertices.size());
    s.vertices.push_back(c);
    s.vertices.push_back(c + glm::vec3(0.5f, 0.0f, 0.0f));
    s.vertices.push_back(c + glm::vec3(0.0f, 0.5f, 0.0f));
    s.triangles.push_back(Triangle{{v, v + 1, v + 2}, 0});
  }
  const PreparedScene p = prepared(s, SlotOrder::Auto);
  double slot_path = 0.0, id_path = 0.0;
  for (std::size_t k = 1; k < centres.size(); ++k) {
    slot_path += glm::distance(centres[static_cast<std::size_t>(p.slot_prims[k])],
                               centres[static_cast<std::size_t>(p.slot_prims[k - 1])]);
    id_path += glm::distance(centres[k], centres[k - 1]);
  }
  EXPECT_LT(slot_path * 10.0, id_path) << "slot order " << slot_path << ", id order " << id_path;
  EXPECT_LT(slot_path, 2.0 * static_cast<double>(centres.size()));
  s.triangles.pop_back();
  EXPECT_TRUE(identity(prepared(s, SlotOrder::Auto)));
}

// TBB's trace in both of its walks (OCTRACE_TBB_PACKETS, test_backend_packets.cpp), on the layouts
// and traversals that read leaf references, and a scene of ties.
TEST(TriangleSlots, SameHitsAsTheIdOrder) {
  struct Case {
    Scene scene;
    std::vector<OctRay> rays;
  };
  std::vector<Case> cases;
  for (const char* spec : {"builtin:default", "builtin:sphere:6"}) {
    Scene s = load_scene(spec);
    const FrameParams frame = make_frame(*s.camera, s.lights, s.background, 61, 43);
    std::vector<OctRay> rays = camera_rays(frame);
    cases.push_back(Case{std::move(s), std::move(rays)});
  }
  cases.push_back(Case{coplanar_pair(), down_rays(0.2f, 0.4f, 16)});
  const PreparedScene pair_slots = prepared(cases.back().scene, true);
  ASSERT_EQ(pair_slots.slot_prims[0], 1) << "the pair's slots are in id order; no tie is tested";
  for (const bool packets : {true, false}) {
    setenv("OCTRACE_TBB_PACKETS", packets ? "on" : "off", 1);
    const std::unique_ptr<Backend> tbb = create_backend("tbb");
    for (const auto& [layout, traversal] :
         {std::pair{Layout::Sparse, Traversal::Ordered}, std::pair{Layout::Hash, Traversal::Bfs},
          std::pair{Layout::Linear, Traversal::Ordered},
          std::pair{Layout::Exhaustive, Traversal::Bfs}}) {
      for (const Case& c : cases) {
        const std::string what = c.scene.source + " " + layout_name(layout) + ":" +
                                 traversal_name(traversal) + (packets ? " packets" : " rays");
        const std::vector<OctHit> slotted =
            trace(*tbb, prepared(c.scene, true, layout, traversal), c.rays);
        const std::vector<OctHit> in_order =
            trace(*tbb, prepared(c.scene, false, layout, traversal), c.rays);
        const std::size_t hits = expect_same(slotted, in_order, what);
        EXPECT_GT(hits, c.rays.size() / 8) << what << ": the scene is barely hit";
        if (c.scene.source == "coplanar pair")
          for (const OctHit& h : slotted) ASSERT_EQ(h.prim, 0) << what << ": a tie went to id 1";
      }
    }
  }
  unsetenv("OCTRACE_TBB_PACKETS");
}

TEST(TriangleSlots, OpenclGivesTheIdOrdersHits) {
  std::unique_ptr<Backend> opencl;
  OCT_BACKEND_OR_SKIP(opencl, "opencl");
  for (const Scene& s : {load_scene("builtin:default"), coplanar_pair()}) {
    const std::vector<OctRay> rays =
        s.camera ? camera_rays(make_frame(*s.camera, s.lights, s.background, 61, 43))
                 : down_rays(0.2f, 0.4f, 16);
    const std::size_t hits = expect_same(trace(*opencl, prepared(s, true), rays),
                                         trace(*opencl, prepared(s, false), rays), s.source);
    EXPECT_GT(hits, rays.size() / 8) << s.source;
  }
}

TEST(TriangleSlots, UploadRefusesABadSlotTable) {
  const Scene s = load_scene("builtin:default");
  const PreparedScene good = prepared(s, true);
  const std::size_t last = s.prim_count() - 1;  // a sphere's slot
  auto refused = [&](PreparedScene p, const std::string& want) {
    try {
      check_prepared_scene(p, "test");
      ADD_FAILURE() << "accepted; wanted: " << want;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(want), std::string::npos) << e.what();
    }
  };
  PreparedScene twice = good;  // slot 1 holds slot 0's primitive as well
  twice.slot_prims[1] = twice.slot_prims[0];
  refused(twice, "slot 1 holds primitive " + std::to_string(good.slot_prims[0]));
  PreparedScene outside = good;
  outside.slot_prims[0] = static_cast<std::int32_t>(s.prim_count());
  refused(outside, "not below prim_count");
  PreparedScene moved = good;  // a sphere and a triangle exchange slots
  std::swap(moved.slot_prims[0], moved.slot_prims[last]);
  moved.tri_vertices = tri_vertices_of(moved);
  refused(moved, "each sphere must be in the slot of its own id");
  PreparedScene stale = good;  // tri_vertices no longer follows the slots
  std::swap(stale.slot_prims[0], stale.slot_prims[1]);
  refused(stale, "(slot 0; tri_vertices_of gives the buffer)");
  // prepare_scene and the builders refuse an order that is not a permutation.
  const PackedLayout layout =
      pack_layout(build_octree(s, OctreeParams{}), Layout::Sparse, LayoutLimits{});
  std::vector<std::uint32_t> order(s.triangles.size());
  std::iota(order.begin(), order.end(), 0u);
  order[1] = 0u;
  OctreeBuildOptions build;
  build.triangle_slots = order;
  EXPECT_THROW(prepare_scene(s, layout, s.features(), order), Error);
  EXPECT_THROW(build_octree(s, OctreeParams{}, build), Error);
  EXPECT_THROW(build_sparse_layout(s, OctreeParams{}, LayoutLimits{}, build), Error);
  order.pop_back();
  build.triangle_slots = order;
  EXPECT_THROW(prepare_scene(s, layout, s.features(), order), Error);
  EXPECT_THROW(build_octree(s, OctreeParams{}, build), Error);
}

}  // namespace
}  // namespace octrace
