// The TBB backend's packet trace (core/kernel/octree/traverse_packet.h, entry_trace_packet): eight
// consecutive rays walk the tree together, and each must get the very record it gets walking alone
// (OCTRACE_TBB_PACKETS=off, entry_trace_ray; the packets under =on), bit for bit: the same
// primitive, t and flags, and the same nodes visited (a lane's walk is its one-ray walk,
// traverse_packet.h). Camera rays (coherent: the packets the trace path is for), at a width that is
// no multiple of 8 so that packets straddle rows and the image's centre (mixed direction signs: the
// one-by-one fallback), on triangles (the per-lane triangle test), spheres and the Moller-Trumbore
// test (the per-lane primitive test), on every octree layout, with per-ray t ranges that cut some
// hits off.
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>

#include "octrace/accuracy.h"
#include "octrace/pipeline.h"
#include "octrace/reference.h"
#include "octrace/registry.h"
#include "octrace/scenes.h"
#include "test_support.h"

namespace octrace {
namespace {

// OCTRACE_TBB_PACKETS for the backend calls of a scope: "on" (packets in every kernel copy, the
// baseline x86-64 ones of linear and hash too, which trace ray by ray by default) or "off".
class PacketsEnv {
 public:
  explicit PacketsEnv(bool packets) { setenv("OCTRACE_TBB_PACKETS", packets ? "on" : "off", 1); }
  ~PacketsEnv() { unsetenv("OCTRACE_TBB_PACKETS"); }
  PacketsEnv(const PacketsEnv&) = delete;
  PacketsEnv& operator=(const PacketsEnv&) = delete;
};

std::vector<OctHit> trace_tbb(const PreparedRun& run, const std::vector<OctRay>& rays,
                              bool packets) {
  const PacketsEnv env(packets);
  std::unique_ptr<Backend> backend = create_backend("tbb");
  auto ds = backend->upload(run.prepared);
  std::vector<OctHit> hits;
  backend->trace(*ds, rays, hits);
  return hits;
}

// The scene's camera rays at 61x43, then the same rays again with every third ray's tmax cut to
// just past the middle of its hit distance and every fifth's tmin moved up to it (found by a first
// trace), so that lanes of one packet carry different t ranges.
std::vector<OctRay> packet_rays(const Scene& s, const PreparedRun& run) {
  const FrameParams frame = make_frame(*s.camera, s.lights, s.background, 61, 43);
  std::vector<OctRay> rays = camera_rays(frame);
  const std::vector<OctHit> first = trace_tbb(run, rays, false);
  const std::size_t n = rays.size();
  for (std::size_t i = 0; i < n; ++i) {
    OctRay r = rays[i];
    if (first[i].prim >= 0) {
      if (i % 3 == 0) r.dir_tmax.w = first[i].t * 0.5f;
      if (i % 5 == 0) r.org_tmin.w = first[i].t * 0.5f;
    }
    rays.push_back(r);
  }
  return rays;
}

// Lanes that packet_setup must set aside or handle as the one-ray setup does, spread over the
// packets: rays that ray_is_valid refuses (a NaN origin, a zero direction, tmin above tmax, a
// NaN tmax), direction components of -0 and +0 (signs a packet's lanes may then not share), and
// directions along an axis.
void add_hard_lanes(std::vector<OctRay>& rays) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (std::size_t i = 0; i < rays.size(); ++i) {
    OctRay& r = rays[i];
    if (i % 4 == 1) r.dir_tmax.x = -0.0f;
    if (i % 6 == 2) r.dir_tmax.y = 0.0f;
    if (i % 9 == 4) {
      r.dir_tmax.x = 0.0f;
      r.dir_tmax.y = -0.0f;
      r.dir_tmax.z = r.dir_tmax.z < 0.0f ? -1.0f : 1.0f;
    }
    if (i % 7 == 3) r.org_tmin.x = nan;
    if (i % 11 == 5) r.dir_tmax.x = r.dir_tmax.y = r.dir_tmax.z = 0.0f;
    if (i % 13 == 7) r.org_tmin.w = 2.0f, r.dir_tmax.w = 1.0f;
    if (i % 17 == 8) r.dir_tmax.w = nan;
  }
}

void expect_packets_match(const std::string& spec, Layout layout, TriangleTest triangle,
                          bool hard_lanes = false) {
  SCOPED_TRACE(spec + " " + layout_name(layout) +
               (triangle == TriangleTest::MollerTrumbore ? " mt" : " watertight") +
               (hard_lanes ? " hard lanes" : ""));
  const Scene s = load_scene(spec);
  PipelineOptions o;
  o.layout = layout;
  o.traversal = Traversal::Ordered;
  o.accuracy.triangle = triangle;
  const PreparedRun run = prepare_run(s, o);
  std::vector<OctRay> rays = packet_rays(s, run);
  if (hard_lanes) add_hard_lanes(rays);
  const std::vector<OctHit> alone = trace_tbb(run, rays, false);
  const std::vector<OctHit> packed = trace_tbb(run, rays, true);
  ASSERT_EQ(alone.size(), rays.size());
  ASSERT_EQ(packed.size(), rays.size());
  std::size_t hits = 0, mismatches = 0, refused = 0;
  for (std::size_t i = 0; i < rays.size(); ++i) {
    hits += alone[i].prim >= 0;
    refused += alone[i].nodes_visited == 0u;
    if (std::memcmp(&alone[i], &packed[i], sizeof(OctHit)) != 0 && ++mismatches <= 5)
      ADD_FAILURE() << "ray " << i << ": alone prim " << alone[i].prim << " t " << alone[i].t
                    << " nodes " << alone[i].nodes_visited << " flags " << alone[i].flags
                    << ", in a packet prim " << packed[i].prim << " t " << packed[i].t << " nodes "
                    << packed[i].nodes_visited << " flags " << packed[i].flags;
  }
  EXPECT_EQ(mismatches, 0u);
  EXPECT_GT(hits, rays.size() / 8) << "the scene is barely hit; the test would prove little";
  // Refused rays visit no node (nor do rays that miss the root's cube, which camera rays framing
  // the scene rarely do): the hard lanes must be there.
  if (hard_lanes) EXPECT_GT(refused, rays.size() / 8);
}

TEST(TbbPackets, TrianglesOnEveryLayout) {
  for (Layout layout : {Layout::Sparse, Layout::Hash, Layout::Linear})
    expect_packets_match("builtin:sphere:3", layout, TriangleTest::Watertight);
}

TEST(TbbPackets, RefusedSignedZeroAndAxisLanes) {
  expect_packets_match("builtin:sphere:3", Layout::Sparse, TriangleTest::Watertight, true);
  expect_packets_match("builtin:default", Layout::Sparse, TriangleTest::Watertight, true);
}

TEST(TbbPackets, MollerTrumboreTriangles) {
  expect_packets_match("builtin:sphere:3", Layout::Sparse, TriangleTest::MollerTrumbore);
}

TEST(TbbPackets, SpheresAndTriangles) {
  expect_packets_match("builtin:default", Layout::Sparse, TriangleTest::Watertight);
  expect_packets_match("builtin:points:4000", Layout::Sparse, TriangleTest::Watertight);
}

// A lit frame at 61x43 with the scene's own effects (shadows, mirrors, glass where it has them):
// render traces each tile row's primary rays as packets (entry_render_packet), and every pixel,
// colour and counters, must be the one rendered ray by ray.
void expect_same_pixels(const std::string& spec, std::uint32_t spp) {
  SCOPED_TRACE(spec + " spp " + std::to_string(spp));
  const Scene s = load_scene(spec);
  const PreparedRun run = prepare_run(s, PipelineOptions{});
  FrameParams frame = make_frame(*s.camera, s.lights, s.background, 61, 43);
  apply_frame_accuracy(frame.frame, OffsetOptions{}, spp);
  std::vector<OctPixel> pixels[2];
  for (int packets = 0; packets < 2; ++packets) {
    const PacketsEnv env(packets != 0);
    std::unique_ptr<Backend> backend = create_backend("tbb");
    auto ds = backend->upload(run.prepared);
    backend->render(*ds, frame, pixels[packets]);
  }
  ASSERT_EQ(pixels[0].size(), std::size_t{61} * 43);
  ASSERT_EQ(pixels[1].size(), pixels[0].size());
  std::size_t differing = 0, hit = 0;
  for (std::size_t i = 0; i < pixels[0].size(); ++i) {
    hit += pixels[0][i].hit.prim >= 0;
    if (std::memcmp(&pixels[0][i], &pixels[1][i], sizeof(OctPixel)) != 0 && ++differing <= 5)
      ADD_FAILURE() << "pixel " << i << ": alone prim " << pixels[0][i].hit.prim << " nodes "
                    << pixels[0][i].hit.nodes_visited << " colour " << pixels[0][i].color.x
                    << ", in a packet prim " << pixels[1][i].hit.prim << " nodes "
                    << pixels[1][i].hit.nodes_visited << " colour " << pixels[1][i].color.x;
  }
  EXPECT_EQ(differing, 0u);
  EXPECT_GT(hit, pixels[0].size() / 8) << "the scene is barely hit; the test would prove little";
}

TEST(TbbPackets, RenderedPixels) {
  expect_same_pixels("builtin:default", 1);
  expect_same_pixels("builtin:room", 1);
  // Triangles only: packets test some leaves from the leaf corners, and count their tests alike.
  expect_same_pixels("builtin:sphere:3", 1);
  expect_same_pixels("builtin:points:4000", 2);
}

// The leaf corners (octree/sparse/corners.h) change no hit and no count: the same rays with and
// without them give the same records, bit for bit, in packets (where the block test takes some
// leaves and packet_prim the others) and ray by ray (blocks for leaves of 3 or more triangles).
TEST(TbbPackets, LeafCornersChangeNoHit) {
  std::vector<std::string> specs = {"builtin:sphere:3", "builtin:boxes"};
  const auto bunny = test::model_path("bun_zipper_res4.ply");
  if (std::filesystem::exists(bunny)) specs.push_back(bunny.string());
  for (const std::string& spec : specs) {
    SCOPED_TRACE(spec);
    const Scene s = load_scene(spec);
    PipelineOptions o;
    o.layout = Layout::Sparse;
    o.traversal = Traversal::Ordered;
    const PreparedRun with = prepare_run(s, o);
    o.leaf_corners = false;
    const PreparedRun without = prepare_run(s, o);
    ASSERT_NE(with.prepared.info.sparse.flags & OCT_SPARSE_LEAF_CORNERS, 0u);
    ASSERT_EQ(without.prepared.info.sparse.flags & OCT_SPARSE_LEAF_CORNERS, 0u);
    std::vector<OctRay> rays = packet_rays(s, with);
    add_hard_lanes(rays);
    // In packets and ray by ray (the one-ray leaf test reads the corners too, leaf_test.h).
    for (const bool packets : {true, false}) {
      SCOPED_TRACE(packets ? "packets" : "ray by ray");
      const std::vector<OctHit> a = trace_tbb(with, rays, packets);
      const std::vector<OctHit> b = trace_tbb(without, rays, packets);
      ASSERT_EQ(a.size(), rays.size());
      ASSERT_EQ(b.size(), rays.size());
      std::size_t mismatches = 0, hits = 0;
      for (std::size_t i = 0; i < rays.size(); ++i) {
        hits += a[i].prim >= 0;
        if (std::memcmp(&a[i], &b[i], sizeof(OctHit)) != 0 && ++mismatches <= 5)
          ADD_FAILURE() << "ray " << i << ": with corners prim " << a[i].prim << " t " << a[i].t
                        << " nodes " << a[i].nodes_visited << ", without prim " << b[i].prim
                        << " t " << b[i].t << " nodes " << b[i].nodes_visited;
      }
      EXPECT_EQ(mismatches, 0u);
      EXPECT_GT(hits, rays.size() / 8) << "the scene is barely hit; the test would prove little";
    }
  }
}

TEST(TbbPackets, Bunny) {
  const auto p = test::model_path("bun_zipper_res4.ply");
  if (!std::filesystem::exists(p)) GTEST_SKIP() << p << " not found";
  expect_packets_match(p.string(), Layout::Sparse, TriangleTest::Watertight);
}

}  // namespace
}  // namespace octrace
