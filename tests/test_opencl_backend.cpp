// OpenCL-specific behaviour: the program build, the program cache, device choice, struct layout,
// buffer limits and the floating-point semantics PoCL gives the shared kernel. The kernel source's
// flattening and embedding are in test_opencl_source.cpp.
// Cross-backend conformance (every scene x layout against the reference) is in test_conformance.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "octrace/error.h"
#include "octrace/kernel_types.h"
#include "octrace/pipeline.h"
#include "octrace/registry.h"
#include "octrace/scenes.h"
#include "octrace/struct_layout.h"
#include "opencl_backend.h"
#include "opencl_launch.h"
#include "opencl_test_skip.h"
#include "test_support.h"

namespace octrace {
namespace {

namespace ocl = opencl_internal;

std::string read_source_file(const std::string& rel) {
  std::ifstream in(std::string(OCTRACE_SOURCE_DIR) + "/" + rel, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

float4 f4(float x, float y, float z, float w) { return float4{x, y, z, w}; }

// A triangle (prim 0) in the z = 0 plane around the origin and a sphere (prim 1) of radius 0.5 at
// (3, 0, 0), in one root leaf that every layout can express: linear (root at 0) and hash (one
// slot of one entry holding key 1) see the same single node.
PreparedScene tiny_scene(std::uint32_t layout, std::uint32_t features) {
  PreparedScene s;
  s.vertices = {f4(-1, -1, 0, 0), f4(1, -1, 0, 0), f4(0, 1, 0, 0)};
  s.spheres = {f4(3, 0, 0, 0.5f)};
  s.prims = {OctPrim{0, 1, 2, (OCT_PRIM_TRIANGLE << OCT_PRIM_KIND_SHIFT) | 0u},
             OctPrim{0, -1, -1, (OCT_PRIM_SPHERE << OCT_PRIM_KIND_SHIFT) | 0u}};
  OctMaterial m{};
  m.ambient = f4(0.1f, 0.1f, 0.1f, 0);
  m.diffuse = f4(0.7f, 0.6f, 0.5f, 0);
  m.specular = f4(0.2f, 0.2f, 0.2f, 16.0f);
  s.materials = {m};
  OctLinearNode root{};
  root.box = f4(1, 0, 0, 3);
  root.key = 1;
  root.leaf = 0;
  root.kind = OCT_NODE_LEAF;
  root.level = 0;
  s.linear_nodes = {root};
  s.hash_nodes = {OctHashNode{root.box, root.key, root.leaf, root.kind, root.level}};
  s.leaf_matrix = {0, 1};                                          // 2 rows x 1 column
  s.sparse_nodes = {OctSparseNode{OCT_SPARSE_LEAF_BIT | 2u, 0u}};  // a root leaf with both
  s.sparse_prims = {0, 1};
  s.sparse_prims16 = {0};
  s.sparse_prims8 = {0};
  s.sparse_corners = {0.0f};
  s.prim_normals = {OctPrimNormals{-1, -1, -1, -1}, OctPrimNormals{-1, -1, -1, -1}};
  s.slot_prims = slot_prims_in_id_order(s.prims.size());
  s.tri_vertices = tri_vertices_of(s);
  s.normals = {f4(0, 0, 1, 0)};
  OctSceneInfo& i = s.info;
  i.root_box = root.box;
  i.prim_count = 2;
  i.vertex_count = 3;
  i.sphere_count = 1;
  i.material_count = 1;
  i.linear.node_count = 1;
  i.hash.slots = 1;
  i.hash.bucket = 1;
  i.leaf_matrix.columns = 1;
  i.leaf_matrix.rows = 2;
  i.sparse.node_count = 1;
  i.sparse.prim_refs = 2;
  i.layout = layout;
  i.traversal = layout == OCT_LAYOUT_SPARSE ? OCT_TRAVERSAL_ORDERED : OCT_TRAVERSAL_BFS;
  i.features = features;
  i.max_depth = 0;
  s.sparse_bounds = sparse_bounds_of(s);  // after the info: it reads the root cube
  return s;
}

OctRay ray(float ox, float oy, float oz, float dx, float dy, float dz, float tmin = 0.0f,
           float tmax = INFINITY) {
  return OctRay{f4(ox, oy, oz, tmin), f4(dx, dy, dz, tmax)};
}

// Camera on +z looking at the origin, square image.
FrameParams tiny_frame(std::uint32_t w, std::uint32_t h) {
  FrameParams f;
  f.frame.eye = f4(0, 0, 5, 0);
  f.frame.forward = f4(0, 0, -1, 0);
  f.frame.right = f4(1, 0, 0, 0);
  f.frame.up = f4(0, 1, 0, 0);
  f.frame.background = f4(0.25f, 0.5f, 0.75f, 0);
  const float s = std::tan(0.5f * 45.0f * 3.14159265f / 180.0f);
  f.frame.scale_x = s * static_cast<float>(w) / static_cast<float>(h);
  f.frame.scale_y = s;
  f.frame.width = w;
  f.frame.height = h;
  f.frame.row_count = h;
  f.lights = {OctLight{f4(0, 2, 6, 0), f4(1, 1, 1, 0)}};
  f.frame.light_count = 1;
  return f;
}

constexpr std::uint32_t kTinyFeatures =
    OCT_FEATURE_TRIANGLES | OCT_FEATURE_SPHERES | OCT_FEATURE_SPECULAR;

TEST(OpenclInfo, ListsPlatformsAndDevices) {
  const auto lines = opencl_info_lines();
  ASSERT_FALSE(lines.empty());
  const BackendStatus st = opencl_backend_status({});
  if (!st.usable) {
    GTEST_SKIP() << "no OpenCL device: " << st.detail << " (info: " << lines.front() << ")";
  }
  std::string all;
  for (const auto& l : lines) all += l + "\n";
  EXPECT_NE(all.find("OpenCL platform 0: "), std::string::npos) << all;
  EXPECT_NE(all.find("device 0: "), std::string::npos) << all;
  EXPECT_NE(all.find("compute units"), std::string::npos) << all;
  EXPECT_NE(all.find("max allocation"), std::string::npos) << all;
  EXPECT_NE(all.find("fp64 "), std::string::npos) << all;
  EXPECT_NE(all.find("OpenCL C "), std::string::npos) << all;
  // The generic program's kernels, with what decides whether a work-group fits (issue 7).
  EXPECT_NE(all.find("device 0 kernels of the generic program:"), std::string::npos) << all;
  for (const char* k : {"oct_render: ", "oct_trace: "}) {
    const std::size_t at = all.find(k);
    ASSERT_NE(at, std::string::npos) << all;
    const std::string line = all.substr(at, all.find('\n', at) - at);
    EXPECT_NE(line.find("bytes of private memory per work-item"), std::string::npos) << line;
    EXPECT_NE(line.find("work-groups of up to "), std::string::npos) << line;
    EXPECT_NE(line.find("launched in groups of "), std::string::npos) << line;
  }
  EXPECT_TRUE(st.compiled);
  EXPECT_EQ(st.name, "opencl");
}

TEST(OpenclLaunch, WorkGroupsFitTheKernelAndTheDevice) {
  namespace d = opencl_detail;
  const d::DeviceLimits cpu{4096, {4096, 4096, 4096}, true};
  const d::DeviceLimits gpu{1024, {1024, 1024, 64}, false};
  // PoCL's numbers for the trace kernel: 64, whatever the ray count.
  EXPECT_EQ(d::trace_local_size({4096, 8, 1024}, cpu), 64u);
  EXPECT_EQ(d::trace_local_size({4096, 32, 4096}, gpu), 64u);
  // A kernel that allows fewer: the largest multiple of the preferred size, else the limit.
  EXPECT_EQ(d::trace_local_size({40, 16, 0}, gpu), 32u);
  EXPECT_EQ(d::trace_local_size({5, 8, 0}, gpu), 5u);
  // A CPU device caps a group's reported private memory at kCpuGroupPrivateBytes.
  EXPECT_EQ(d::trace_local_size({4096, 8, 16384}, cpu), 16u);
  using Shape = std::array<std::size_t, 2>;
  EXPECT_EQ(d::render_local_size(8, 8, {4096, 8, 1024}, cpu), (Shape{8, 8}));
  EXPECT_EQ(d::render_local_size(3, 5, {4096, 8, 1024}, cpu), (Shape{3, 5}));
  EXPECT_EQ(d::render_local_size(64, 64, {4096, 8, 1024}, cpu), (Shape{16, 16}));
  EXPECT_EQ(d::render_local_size(64, 64, {4096, 32, 1024}, gpu), (Shape{32, 32}));
  EXPECT_EQ(d::render_local_size(8, 8, {256, 32, 0}, d::DeviceLimits{256, {4, 256, 1}, false}),
            (Shape{4, 8}));
  EXPECT_EQ(d::round_up(3000, 64), 3008u);
  EXPECT_EQ(d::round_up(64, 64), 64u);
  EXPECT_EQ(d::round_up(1, 8), 8u);
}

TEST(OpenclProgram, EmbeddedSourceBuildsForEveryLayout) {
  OCL_DEVICE_OR_SKIP();
  const std::string src = ocl::embedded_kernel_source().text;
  for (std::uint32_t layout : {OCT_LAYOUT_EXHAUSTIVE, OCT_LAYOUT_LINEAR, OCT_LAYOUT_HASH}) {
    const std::string opts =
        ocl::program_build_options({}, layout, OCT_TRAVERSAL_BFS, OCT_FEATURE_ALL);
    EXPECT_NE(opts.find("-cl-std=CL1.2"), std::string::npos) << opts;
    EXPECT_NE(opts.find("-DOCT_LAYOUT_FIXED=" + std::to_string(layout)), std::string::npos);
    EXPECT_NE(opts.find("-DOCT_TRAVERSAL_FIXED=" + std::to_string(OCT_TRAVERSAL_BFS)),
              std::string::npos)
        << opts;
    EXPECT_NE(opts.find("-DOCT_FEATURES_FIXED=0x3fu"), std::string::npos) << opts;
    for (const char* banned : {"fast", "unsafe", "mad-enable", "finite-math", "no-signed-zeros"}) {
      EXPECT_EQ(opts.find(banned), std::string::npos) << opts;
    }
    const auto t0 = std::chrono::steady_clock::now();
    EXPECT_NO_THROW(ocl::build_program({}, src, opts)) << opts;
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    std::printf("clBuildProgram, layout %u: %.0f ms\n", layout, ms);
  }
}

TEST(OpenclProgram, BrokenBuildReportsLogAndOptions) {
  OCL_DEVICE_OR_SKIP();
  const std::string src =
      "__kernel void broken(__global float *out) { out[0] = oct_no_such_symbol; }\n";
  try {
    ocl::build_program({}, src, "-cl-std=CL1.2 -DOCT_TEST_MARKER=17");
    FAIL() << "a broken program built";
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("clBuildProgram"), std::string::npos) << msg;
    EXPECT_NE(msg.find("CL_BUILD_PROGRAM_FAILURE (-11)"), std::string::npos) << msg;
    EXPECT_NE(msg.find("-DOCT_TEST_MARKER=17"), std::string::npos) << msg;
    EXPECT_NE(msg.find("oct_no_such_symbol"), std::string::npos) << "no build log: " << msg;
  }
}

TEST(OpenclProgram, CacheHitOnSecondUploadOfTheSameVariant) {
  OCL_DEVICE_OR_SKIP();
  auto a = make_opencl_backend({});
  const PreparedScene scene = tiny_scene(OCT_LAYOUT_LINEAR, kTinyFeatures);
  const auto s0 = ocl::program_cache_stats();
  auto d1 = a->upload(scene);
  const auto s1 = ocl::program_cache_stats();
  auto d2 = a->upload(scene);
  const auto s2 = ocl::program_cache_stats();
  EXPECT_EQ(s1.misses + s1.hits, s0.misses + s0.hits + 1);
  EXPECT_EQ(s2.misses, s1.misses) << "the second upload rebuilt the program";
  EXPECT_EQ(s2.hits, s1.hits + 1);
  // Another backend instance on the same device shares the process-wide cache.
  auto b = make_opencl_backend({});
  auto d3 = b->upload(scene);
  EXPECT_EQ(ocl::program_cache_stats().misses, s1.misses);
  // A different feature mask is another variant.
  auto d4 = a->upload(tiny_scene(OCT_LAYOUT_LINEAR, OCT_FEATURE_ALL));
  EXPECT_EQ(ocl::program_cache_stats().misses, s1.misses + 1);
  std::printf("program builds so far: %llu, %.0f ms in clBuildProgram\n",
              static_cast<unsigned long long>(ocl::program_cache_stats().misses),
              ocl::program_cache_stats().build_ms);
}

TEST(OpenclDevice, SelectsByIndexAndSubstring) {
  OCL_DEVICE_OR_SKIP();
  auto first = make_opencl_backend({});
  BackendOptions by_index;
  by_index.device = "0";
  auto b0 = make_opencl_backend(by_index);
  EXPECT_FALSE(b0->device_description().empty());
  // The description starts with "platform / device"; a case-changed piece of it selects it.
  const std::string desc = b0->device_description();
  const std::size_t slash = desc.find(" / ");
  ASSERT_NE(slash, std::string::npos) << desc;
  std::string piece = desc.substr(slash + 3, 6);
  for (char& c : piece) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  BackendOptions by_name;
  by_name.device = piece;
  auto bn = make_opencl_backend(by_name);
  EXPECT_EQ(bn->device_description(), desc);
  BackendOptions by_platform;
  by_platform.device = desc.substr(0, std::min<std::size_t>(slash, 8));
  EXPECT_NO_THROW(make_opencl_backend(by_platform));
}

TEST(OpenclDevice, NonMatchingDeviceIsAClearError) {
  OCL_DEVICE_OR_SKIP();
  for (const char* want : {"no-such-opencl-device-xyz", "9999"}) {
    BackendOptions o;
    o.device = want;
    try {
      make_opencl_backend(o);
      ADD_FAILURE() << "--device " << want << " was accepted";
    } catch (const OptionError& e) {
      const std::string msg = e.what();
      EXPECT_EQ(msg.rfind("--device: ", 0), 0u) << msg;
      EXPECT_NE(msg.find(want), std::string::npos) << msg;
      EXPECT_NE(msg.find("0: "), std::string::npos) << "the message should list devices: " << msg;
    }
    const BackendStatus st = opencl_backend_status(o);
    EXPECT_FALSE(st.usable);
    EXPECT_NE(st.detail.find(want), std::string::npos) << st.detail;
  }
}

TEST(OpenclProbe, StructLayoutMatchesHost) {
  OCL_DEVICE_OR_SKIP();
  auto b = make_opencl_backend({});
  const auto host = host_struct_layout();
  const auto dev = b->probe_struct_layout();
  EXPECT_EQ(dev, host);
}

TEST(OpenclTrace, KnownHitsInATinySceneForEveryLayout) {
  OCL_DEVICE_OR_SKIP();
  auto b = make_opencl_backend({});
  const std::vector<OctRay> rays = {
      ray(0, -0.2f, 5, 0, 0, -1),        // triangle at t = 5
      ray(3, 0, 5, 0, 0, -1),            // sphere front at t = 4.5
      ray(0, 0, 5, 0, 0, 1),             // away from everything
      ray(0, -0.2f, 5, 0, 0, -2),        // t counts in units of the direction
      ray(0, -0.2f, 5, 0, 0, -1, 0, 4),  // tmax before the triangle
      ray(3, 0, 0, 0, 0, -1),            // from the sphere's centre: far side at 0.5
      ray(NAN, 0, 5, 0, 0, -1),          // invalid input hits nothing
  };
  for (std::uint32_t layout :
       {OCT_LAYOUT_EXHAUSTIVE, OCT_LAYOUT_LINEAR, OCT_LAYOUT_HASH, OCT_LAYOUT_SPARSE}) {
    SCOPED_TRACE("layout " + std::to_string(layout));
    auto scene = b->upload(tiny_scene(layout, kTinyFeatures));
    std::vector<OctHit> hits;
    const RenderTimings t = b->trace(*scene, rays, hits);
    EXPECT_GE(t.kernel_ms, 0.0);
    EXPECT_GE(t.transfer_ms, 0.0);
    ASSERT_EQ(hits.size(), rays.size());
    EXPECT_EQ(hits[0].prim, 0);
    EXPECT_EQ(hits[0].t, 5.0f);
    EXPECT_EQ(hits[1].prim, 1);
    EXPECT_EQ(hits[1].t, 4.5f);
    EXPECT_EQ(hits[2].prim, -1);
    EXPECT_TRUE(std::isinf(hits[2].t));
    EXPECT_EQ(hits[3].prim, 0);
    EXPECT_EQ(hits[3].t, 2.5f);
    EXPECT_EQ(hits[4].prim, -1);
    EXPECT_EQ(hits[5].prim, 1);
    EXPECT_EQ(hits[5].t, 0.5f);
    EXPECT_EQ(hits[6].prim, -1);
    if (layout != OCT_LAYOUT_EXHAUSTIVE) {
      EXPECT_EQ(hits[0].nodes_visited, 1u);
    }
    // An empty ray set is an empty answer, not a zero-sized launch.
    std::vector<OctHit> none(3);
    b->trace(*scene, {}, none);
    EXPECT_TRUE(none.empty());
  }
}

TEST(OpenclRender, RendersATinySceneAndReusesFrameBuffers) {
  OCL_DEVICE_OR_SKIP();
  auto b = make_opencl_backend({});
  auto scene = b->upload(tiny_scene(OCT_LAYOUT_HASH, kTinyFeatures));
  for (auto [w, h] : {std::pair{16u, 16u}, std::pair{16u, 16u}, std::pair{13u, 7u}}) {
    SCOPED_TRACE(std::to_string(w) + "x" + std::to_string(h));
    const FrameParams f = tiny_frame(w, h);
    std::vector<OctPixel> px;
    const RenderTimings t = b->render(*scene, f, px);
    ASSERT_EQ(px.size(), std::size_t{w} * h);
    EXPECT_GE(t.kernel_ms, 0.0);  // sanity checks; elapsed time is never asserted (DESIGN.md 8)
    EXPECT_GE(t.transfer_ms, 0.0);
    // The pixel just below the centre sees the triangle; a corner sees the background.
    const OctPixel& centre = px[(h / 2) * w + w / 2];
    EXPECT_EQ(centre.hit.prim, 0);
    EXPECT_GE(centre.hit.t, 5.0f);
    EXPECT_LT(centre.hit.t, 5.1f);
    EXPECT_GT(centre.color.x, 0.1f);  // lit: more than the ambient term
    EXPECT_EQ(centre.rays_primary, 1u);
    const OctPixel& corner = px[0];
    EXPECT_EQ(corner.hit.prim, -1);
    EXPECT_EQ(corner.color.x, 0.25f);
    EXPECT_EQ(corner.color.y, 0.5f);
    EXPECT_EQ(corner.color.z, 0.75f);
    for (const OctPixel& p : px) ASSERT_TRUE(std::isfinite(p.color.x + p.color.y + p.color.z));
  }
  // A frame that names more lights than it carries would read past the lights buffer.
  FrameParams bad = tiny_frame(8, 8);
  bad.frame.light_count = 3;
  std::vector<OctPixel> px;
  EXPECT_THROW(b->render(*scene, bad, px), Error);
  // No lights at all is a valid frame: ambient only.
  FrameParams dark = tiny_frame(8, 8);
  dark.lights.clear();
  dark.frame.light_count = 0;
  b->render(*scene, dark, px);
  EXPECT_NEAR(px[4 * 8 + 4].color.x, 0.1f, 1e-6f);
}

// The OpenCL backend runs the same kernel source as TBB; with contraction off and correctly
// rounded division and sqrt, they agree bit for bit on a real octree.
TEST(OpenclTrace, MatchesTbbBitForBitOnABuiltTree) {
  OCL_DEVICE_OR_SKIP();
  const Scene scene = load_scene("builtin:sphere:2");
  auto ocl_b = create_backend("opencl");
  auto tbb_b = create_backend("tbb");
  std::vector<OctRay> rays;
  for (int j = 0; j < 24; ++j) {
    for (int i = 0; i < 24; ++i) {
      const float x = -1.2f + 2.4f * (i + 0.37f) / 24.0f;
      const float y = -1.2f + 2.4f * (j + 0.61f) / 24.0f;
      rays.push_back(ray(0.1f, 0.05f, 4.0f, x - 0.1f, y - 0.05f, -4.0f));
    }
  }
  for (Layout layout : {Layout::Linear, Layout::Hash}) {
    SCOPED_TRACE(layout_name(layout));
    PipelineOptions po;
    po.layout = layout;
    po.octree.max_depth = 4;
    po.octree.max_prims_per_leaf = 4;
    const PreparedRun run = prepare_run(scene, po);
    auto so = ocl_b->upload(run.prepared);
    auto st = tbb_b->upload(run.prepared);
    std::vector<OctHit> ho, ht;
    ocl_b->trace(*so, rays, ho);
    tbb_b->trace(*st, rays, ht);
    ASSERT_EQ(ho.size(), ht.size());
    std::size_t hits = 0;
    for (std::size_t k = 0; k < ho.size(); ++k) {
      EXPECT_EQ(ho[k].prim, ht[k].prim) << "ray " << k;
      EXPECT_EQ(std::memcmp(&ho[k].t, &ht[k].t, sizeof(float)), 0) << "ray " << k;
      EXPECT_EQ(ho[k].nodes_visited, ht[k].nodes_visited) << "ray " << k;
      hits += ho[k].prim >= 0;
    }
    EXPECT_GT(hits, rays.size() / 3);
  }
}

// Primary hits agree exactly; colours agree to the last few bits (pow in the specular term is
// PoCL's SLEEF-based builtin on the device and glibc's on the host, both within their ulp bounds).
TEST(OpenclRender, MatchesTbbOnTheDefaultScene) {
  OCL_DEVICE_OR_SKIP();
  const Scene scene = load_scene("builtin:default");
  ASSERT_TRUE(scene.camera.has_value());
  const FrameParams frame = make_frame(*scene.camera, scene.lights, scene.background, 40, 32);
  PipelineOptions po;
  po.layout = Layout::Hash;
  po.octree.max_depth = 5;
  const PreparedRun run = prepare_run(scene, po);
  auto ocl_b = create_backend("opencl");
  auto tbb_b = create_backend("tbb");
  auto so = ocl_b->upload(run.prepared);
  auto st = tbb_b->upload(run.prepared);
  std::vector<OctPixel> po_px, pt_px;
  ocl_b->render(*so, frame, po_px);
  tbb_b->render(*st, frame, pt_px);
  ASSERT_EQ(po_px.size(), pt_px.size());
  float max_diff = 0.0f;
  for (std::size_t k = 0; k < po_px.size(); ++k) {
    ASSERT_EQ(po_px[k].hit.prim, pt_px[k].hit.prim) << "pixel " << k;
    ASSERT_EQ(po_px[k].hit.t, pt_px[k].hit.t) << "pixel " << k;
    const float* a = &po_px[k].color.x;
    const float* b = &pt_px[k].color.x;
    for (int c = 0; c < 3; ++c) {
      ASSERT_TRUE(std::isfinite(a[c])) << "pixel " << k;
      max_diff = std::max(max_diff, std::fabs(a[c] - b[c]) / std::max(1.0f, std::fabs(b[c])));
    }
  }
  EXPECT_LT(max_diff, 1e-5f);
  std::printf("largest colour difference against TBB: %g\n", max_diff);
}

TEST(OpenclUpload, RefusesBuffersOverTheAllocationLimit) {
  OCL_DEVICE_OR_SKIP();
  auto b = make_opencl_backend({});
  PreparedScene s = tiny_scene(OCT_LAYOUT_EXHAUSTIVE, kTinyFeatures);
  s.linear_nodes.resize(4);  // 128 bytes; the largest other buffer, tri_vertices, holds 96
  ocl::set_max_alloc_override(112);
  try {
    b->upload(s);
    ADD_FAILURE() << "a 128-byte buffer passed a 112-byte limit";
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("nodes"), std::string::npos) << msg;
    EXPECT_NE(msg.find("128 bytes"), std::string::npos) << msg;
    EXPECT_NE(msg.find("112 bytes"), std::string::npos) << msg;
    EXPECT_NE(msg.find("CL_DEVICE_MAX_MEM_ALLOC_SIZE"), std::string::npos) << msg;
  }
  ocl::set_max_alloc_override(0);
  EXPECT_NO_THROW(b->upload(s));
}

TEST(OpenclUpload, RefusesInconsistentScenes) {
  OCL_DEVICE_OR_SKIP();
  auto b = make_opencl_backend({});
  PreparedScene s = tiny_scene(OCT_LAYOUT_LINEAR, kTinyFeatures);
  s.info.prim_count = 5;
  EXPECT_THROW(b->upload(s), Error);
  s = tiny_scene(OCT_LAYOUT_LINEAR, kTinyFeatures);
  s.spheres.clear();
  EXPECT_THROW(b->upload(s), Error);
  s = tiny_scene(7, kTinyFeatures);  // no such layout
  EXPECT_THROW(b->upload(s), Error);
}

// What PoCL does with the arithmetic the kernel spells out: no contraction into fused
// multiply-adds under FP_CONTRACT OFF, fma exact, and (with -cl-fp32-correctly-rounded-divide-sqrt)
// division and sqrt rounded as on the host.
TEST(OpenclNumerics, NoContractionAndCorrectlyRoundedDivideSqrt) {
  OCL_DEVICE_OR_SKIP();
  const std::string compat = read_source_file("backends/opencl/kernel/compat.h");
  ASSERT_FALSE(compat.empty());
  const std::string src = compat + R"(
__kernel void probe(__global const float *in, __global float *out) {
  out[0] = in[0] * in[1] + in[2];
  out[1] = oct_fmaf(in[0], in[1], in[2]);
  for (int i = 0; i < 64; ++i) {
    out[2 + i] = in[3 + i] / in[3 + 64 + i];
    out[2 + 64 + i] = oct_sqrtf(in[3 + i]);
  }
}
)";
  const float a = 1.0f + std::ldexp(1.0f, -12);
  std::vector<float> in = {a, a, -1.0f};
  std::uint32_t state = 12345u;
  auto next = [&state] {
    state = state * 1664525u + 1013904223u;
    return state;
  };
  for (int i = 0; i < 128; ++i) {
    const float mant = 1.0f + static_cast<float>(next() >> 8) / 16777216.0f;
    in.push_back(std::ldexp(mant, static_cast<int>(next() % 40) - 20));
  }
  const std::vector<float> out = ocl::run_float_kernel({}, src, "probe", in, 2 + 128);
  // a*a = 1 + 2^-11 + 2^-24 rounds to 1 + 2^-11, so the unfused result is 2^-11; a fused one
  // would keep the 2^-24.
  EXPECT_EQ(out[0], std::ldexp(1.0f, -11)) << "a*b+c was contracted into an fma";
  EXPECT_EQ(out[1], std::ldexp(1.0f, -11) + std::ldexp(1.0f, -24)) << "fma is not exact";
  const std::string opts = ocl::program_build_options({}, 0, 0, 0);
  const bool rounded = opts.find("-cl-fp32-correctly-rounded-divide-sqrt") != std::string::npos;
  int div_diff = 0, sqrt_diff = 0;
  for (int i = 0; i < 64; ++i) {
    volatile float num = in[3 + i], den = in[3 + 64 + i];
    const float q = num / den;
    const float r = std::sqrt(static_cast<float>(num));
    div_diff += std::memcmp(&q, &out[2 + i], sizeof(float)) != 0;
    sqrt_diff += std::memcmp(&r, &out[2 + 64 + i], sizeof(float)) != 0;
  }
  if (rounded) {
    EXPECT_EQ(div_diff, 0);
    EXPECT_EQ(sqrt_diff, 0);
  } else {
    std::printf(
        "device without correctly rounded divide/sqrt: %d of 64 quotients and %d of 64 "
        "square roots differ from the host\n",
        div_diff, sqrt_diff);
  }
}

}  // namespace
}  // namespace octrace
