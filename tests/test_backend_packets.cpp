// The packet trace of the TBB and OpenCL backends (core/kernel/octree/traverse_packet.h,
// entry_trace_packet; on OpenCL the packet kernels of entry.cl): eight consecutive rays walk the
// tree together, and each must get the very record it gets walking alone (OCTRACE_TBB_PACKETS=off
// or OCTRACE_OPENCL_PACKETS=off, entry_trace_ray; the packets under =on), bit for bit: the same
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

// The backend's packet switch for the backend calls of a scope: "on" (TBB: packets in every
// kernel copy, the baseline x86-64 ones of linear and hash too, which trace ray by ray by default;
// OpenCL: the packet kernels on any device) or "off".
class PacketsEnv {
 public:
  PacketsEnv(const std::string& backend, bool packets)
      : var_(backend == "opencl" ? "OCTRACE_OPENCL_PACKETS" : "OCTRACE_TBB_PACKETS") {
    setenv(var_, packets ? "on" : "off", 1);
  }
  ~PacketsEnv() { unsetenv(var_); }
  PacketsEnv(const PacketsEnv&) = delete;
  PacketsEnv& operator=(const PacketsEnv&) = delete;

 private:
  const char* var_;
};

std::vector<OctHit> trace_on(const std::string& name, const PreparedRun& run,
                             const std::vector<OctRay>& rays, bool packets) {
  const PacketsEnv env(name, packets);
  std::unique_ptr<Backend> backend = create_backend(name);
  auto ds = backend->upload(run.prepared);
  std::vector<OctHit> hits;
  backend->trace(*ds, rays, hits);
  return hits;
}

std::vector<OctHit> trace_tbb(const PreparedRun& run, const std::vector<OctRay>& rays,
                              bool packets) {
  return trace_on("tbb", run, rays, packets);
}

bool usable(const std::string& name) {
  for (const BackendStatus& b : backend_statuses())
    if (b.name == name) return b.usable;
  return false;
}

#define OCT_OPENCL_OR_SKIP() \
  if (!usable("opencl")) GTEST_SKIP() << "no usable OpenCL device"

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

void expect_packets_match(const std::string& backend, const std::string& spec, Layout layout,
                          TriangleTest triangle, bool hard_lanes = false) {
  SCOPED_TRACE(backend + " " + spec + " " + layout_name(layout) +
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
  const std::vector<OctHit> alone = trace_on(backend, run, rays, false);
  const std::vector<OctHit> packed = trace_on(backend, run, rays, true);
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

void triangles_on_every_layout(const std::string& backend) {
  for (Layout layout : {Layout::Sparse, Layout::Hash, Layout::Linear})
    expect_packets_match(backend, "builtin:sphere:3", layout, TriangleTest::Watertight);
}

void refused_signed_zero_and_axis_lanes(const std::string& backend) {
  expect_packets_match(backend, "builtin:sphere:3", Layout::Sparse, TriangleTest::Watertight, true);
  expect_packets_match(backend, "builtin:default", Layout::Sparse, TriangleTest::Watertight, true);
}

void spheres_and_triangles(const std::string& backend) {
  expect_packets_match(backend, "builtin:default", Layout::Sparse, TriangleTest::Watertight);
  expect_packets_match(backend, "builtin:points:4000", Layout::Sparse, TriangleTest::Watertight);
}

TEST(TbbPackets, TrianglesOnEveryLayout) { triangles_on_every_layout("tbb"); }

TEST(TbbPackets, RefusedSignedZeroAndAxisLanes) { refused_signed_zero_and_axis_lanes("tbb"); }

TEST(TbbPackets, MollerTrumboreTriangles) {
  expect_packets_match("tbb", "builtin:sphere:3", Layout::Sparse, TriangleTest::MollerTrumbore);
}

TEST(TbbPackets, SpheresAndTriangles) { spheres_and_triangles("tbb"); }

// A lit frame at 61x43 with the scene's own effects (shadows, mirrors, glass where it has them):
// render traces each tile row's primary rays as packets (entry_render_packet), and every pixel,
// colour and counters, must be the one rendered ray by ray.
void expect_same_pixels(const std::string& name, const std::string& spec, std::uint32_t spp) {
  SCOPED_TRACE(name + " " + spec + " spp " + std::to_string(spp));
  const Scene s = load_scene(spec);
  const PreparedRun run = prepare_run(s, PipelineOptions{});
  FrameParams frame = make_frame(*s.camera, s.lights, s.background, 61, 43);
  apply_frame_accuracy(frame.frame, OffsetOptions{}, spp);
  std::vector<OctPixel> pixels[2];
  for (int packets = 0; packets < 2; ++packets) {
    const PacketsEnv env(name, packets != 0);
    std::unique_ptr<Backend> backend = create_backend(name);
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
  expect_same_pixels("tbb", "builtin:default", 1);
  expect_same_pixels("tbb", "builtin:room", 1);
  // Triangles only: packets test some leaves from the leaf corners, and count their tests alike.
  expect_same_pixels("tbb", "builtin:sphere:3", 1);
  expect_same_pixels("tbb", "builtin:points:4000", 2);
}

// The leaf corners (octree/sparse/corners.h) change no hit and no count: the same rays with and
// without them give the same records, bit for bit, in packets (where the block test takes some
// leaves and packet_prim the others) and ray by ray (TBB: blocks for leaves of 3 or more
// triangles; OpenCL's one-ray kernels read no corners).
void leaf_corners_change_no_hit(const std::string& backend) {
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
      const std::vector<OctHit> a = trace_on(backend, with, rays, packets);
      const std::vector<OctHit> b = trace_on(backend, without, rays, packets);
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

TEST(TbbPackets, LeafCornersChangeNoHit) { leaf_corners_change_no_hit("tbb"); }

TEST(TbbPackets, Bunny) {
  const auto p = test::model_path("bun_zipper_res4.ply");
  if (!std::filesystem::exists(p)) GTEST_SKIP() << p << " not found";
  expect_packets_match("tbb", p.string(), Layout::Sparse, TriangleTest::Watertight);
}

// OpenCL's packet kernels (on a CPU device, what it runs by default) against its one-ray kernels.
// Every layout's program holds both, and the packets take the layout's own accessors.
TEST(OpenclPackets, TrianglesOnEveryLayout) {
  OCT_OPENCL_OR_SKIP();
  triangles_on_every_layout("opencl");
}

TEST(OpenclPackets, RefusedSignedZeroAndAxisLanes) {
  OCT_OPENCL_OR_SKIP();
  refused_signed_zero_and_axis_lanes("opencl");
}

TEST(OpenclPackets, SpheresAndTriangles) {
  OCT_OPENCL_OR_SKIP();
  spheres_and_triangles("opencl");
}

// A frame whose width (61) is no multiple of the packet width: the last work item of each row
// renders five pixels, and the rows' work items past the frame render none.
TEST(OpenclPackets, RenderedPixels) {
  OCT_OPENCL_OR_SKIP();
  expect_same_pixels("opencl", "builtin:default", 1);
  expect_same_pixels("opencl", "builtin:sphere:3", 1);
}

// On a CPU device OpenCL keeps the corners its packet kernels read (Backend::reads_leaf_corners),
// and they change no hit there either.
TEST(OpenclPackets, LeafCornersChangeNoHit) {
  OCT_OPENCL_OR_SKIP();
  std::unique_ptr<Backend> backend = create_backend("opencl");
  PipelineOptions o;
  o.layout = Layout::Sparse;
  o.traversal = Traversal::Ordered;
  const PreparedRun run = prepare_run(load_scene("builtin:sphere:3"), o);
  ASSERT_NE(run.prepared.info.sparse.flags & OCT_SPARSE_LEAF_CORNERS, 0u);
  const auto ds = backend->upload(run.prepared);
  // The description names the device type: "<device> (CPU, 2 compute units, OpenCL C 1.2)".
  const bool cpu = backend->device_description().find("(CPU, ") != std::string::npos;
  EXPECT_EQ(backend->reads_leaf_corners(), cpu) << backend->device_description();
  EXPECT_EQ((ds->info.sparse.flags & OCT_SPARSE_LEAF_CORNERS) != 0u, backend->reads_leaf_corners());
  leaf_corners_change_no_hit("opencl");
}

TEST(OpenclPackets, Bunny) {
  OCT_OPENCL_OR_SKIP();
  const auto p = test::model_path("bun_zipper_res4.ply");
  if (!std::filesystem::exists(p)) GTEST_SKIP() << p << " not found";
  expect_packets_match("opencl", p.string(), Layout::Sparse, TriangleTest::Watertight);
}

}  // namespace
}  // namespace octrace
