// The CUDA backend. On a machine without a CUDA device (CI, this VM) every device test skips with
// the runtime's reason, and NoDevice proves the backend reports "compiled, but no CUDA device"
// instead of crashing. Variant choice and option checks need no device and always run.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "cuda_api.h"
#include "cuda_backend.h"
#include "launch.h"
#include "octrace/error.h"
#include "octrace/image_io.h"
#include "octrace/kernel_types.h"
#include "octrace/kernel_variants.h"
#include "octrace/pipeline.h"
#include "octrace/registry.h"
#include "octrace/scenes.h"
#include "octrace/struct_layout.h"

namespace octrace {
namespace {

// A triangle in the z = 0 plane around the origin (prim 0) and, optionally, a sphere of radius 0.5
// at (3, 0, 0) (prim 1), packed for the exhaustive layout by hand so the test needs no octree.
PreparedScene tiny_scene(bool with_sphere) {
  PreparedScene p;
  p.vertices = {float4{-1, -1, 0, 0}, float4{1, -1, 0, 0}, float4{0, 1, 0, 0}};
  p.prims = {OctPrim{0, 1, 2, OCT_PRIM_TRIANGLE << OCT_PRIM_KIND_SHIFT}};
  p.spheres = {float4{0, 0, 0, 0}};
  if (with_sphere) {
    p.spheres = {float4{3, 0, 0, 0.5f}};
    p.prims.push_back(OctPrim{0, -1, -1, OCT_PRIM_SPHERE << OCT_PRIM_KIND_SHIFT});
  }
  p.materials = {OctMaterial{float4{0.1f, 0.1f, 0.1f, 0}, float4{0.7f, 0.7f, 0.7f, 0},
                             float4{0.2f, 0.2f, 0.2f, 16.0f}, float4{0, 1.5f, 0, 0}}};
  p.linear_nodes = {OctLinearNode{}};
  p.hash_nodes = {OctHashNode{}};
  p.leaf_matrix = {-1};
  p.sparse_nodes = {OctSparseNode{}};
  p.sparse_prims = {-1};
  p.sparse_prims16 = {0};
  p.sparse_prims8 = {0};
  p.sparse_corners = {0.0f};
  p.prim_normals.assign(p.prims.size(), OctPrimNormals{-1, -1, -1, -1});
  p.slot_prims = slot_prims_in_id_order(p.prims.size());
  p.tri_vertices = tri_vertices_of(p);
  p.normals = {float4{0, 0, 1, 0}};
  OctSceneInfo& i = p.info;
  i.root_box = float4{1, 0, 0, 2.5f};
  i.prim_count = static_cast<std::uint32_t>(p.prims.size());
  i.vertex_count = 3;
  i.sphere_count = with_sphere ? 1 : 0;
  i.material_count = 1;
  i.layout = OCT_LAYOUT_EXHAUSTIVE;
  i.traversal = OCT_TRAVERSAL_BFS;
  i.features =
      OCT_FEATURE_TRIANGLES | OCT_FEATURE_SPECULAR | (with_sphere ? OCT_FEATURE_SPHERES : 0u);
  p.sparse_bounds = sparse_bounds_of(p);
  return p;
}

OctRay ray(float ox, float oy, float oz, float dx, float dy, float dz) {
  return OctRay{float4{ox, oy, oz, 0.0f}, float4{dx, dy, dz, INFINITY}};
}

FrameParams tiny_frame(std::uint32_t w, std::uint32_t h) {
  Camera cam;  // eye (0, 0, 5) looking at the origin, 45 degrees
  return make_frame(cam, {PointLight{glm::vec3(0, 0, 10), glm::vec3(1)}},
                    glm::vec3(0.25f, 0.5f, 0.75f), w, h);
}

// --- No device needed -----------------------------------------------------------------------

TEST(CudaBackendNoDevice, ReportsCompiledButNoDevice) {
  const cuda_detail::DeviceCount dc = cuda_detail::device_count();
  if (dc.count > 0)
    GTEST_SKIP() << "cudaGetDeviceCount reports " << dc.count
                 << " CUDA device(s); this test covers machines without one";
  ASSERT_FALSE(dc.reason.empty());
  try {
    (void)make_cuda_backend(BackendOptions{});
    FAIL() << "make_cuda_backend succeeded without a CUDA device";
  } catch (const BackendUnavailable& e) {
    EXPECT_EQ(std::string(e.what()), "cuda: compiled, but no CUDA device: " + dc.reason);
  }
  EXPECT_THROW((void)create_backend("cuda"), BackendUnavailable);

  const BackendStatus st = cuda_backend_status(BackendOptions{});
  EXPECT_EQ(st.name, "cuda");
  EXPECT_TRUE(st.compiled);
  EXPECT_FALSE(st.usable);
  EXPECT_EQ(st.detail, "compiled, but no CUDA device: " + dc.reason);

  bool listed = false;
  for (const BackendStatus& s : backend_statuses())
    if (s.name == "cuda") listed = s.compiled && !s.usable;
  EXPECT_TRUE(listed) << "backend_statuses() must list cuda as compiled but unusable";

  const auto lines = cuda_info_lines();
  ASSERT_FALSE(lines.empty());
  EXPECT_NE(lines[0].find("no CUDA device"), std::string::npos) << lines[0];
}

TEST(CudaBackendOptions, RejectsImpossibleBlocks) {
  for (auto [bx, by] :
       {std::pair{0u, 8u}, std::pair{8u, 0u}, std::pair{64u, 32u}, std::pair{2048u, 1u}}) {
    BackendOptions o;
    o.block_x = bx;
    o.block_y = by;
    try {
      (void)make_cuda_backend(o);
      ADD_FAILURE() << bx << "x" << by << " was accepted";
    } catch (const OptionError& e) {
      EXPECT_EQ(std::string(e.what()).rfind("--block", 0), 0u) << e.what();
    } catch (const BackendUnavailable& e) {
      ADD_FAILURE() << bx << "x" << by
                    << ": the block must be refused before the device is sought: " << e.what();
    }
  }
}

TEST(CudaVariants, TableFollowsTheVariantList) {
  std::size_t n = 0;
  const cuda_detail::KernelVariantFns* fns = cuda_detail::kernel_variant_fns(&n);
  ASSERT_EQ(n, kernel_variants().size()) << "one compiled entry per variant of the list";
  for (std::size_t i = 0; i < n; ++i) {
    EXPECT_NE(fns[i].render, nullptr) << kernel_variants()[i].name;
    EXPECT_NE(fns[i].trace, nullptr) << kernel_variants()[i].name;
    EXPECT_NE(fns[i].attributes, nullptr) << kernel_variants()[i].name;
  }
  EXPECT_EQ(cuda_detail::probe_word_count(), host_struct_layout().size());
}

// --- Device tests: skip with the reason when there is no usable device ----------------------

class CudaDevice : public testing::Test {
 protected:
  void SetUp() override {
    const BackendStatus st = cuda_backend_status(BackendOptions{});
    if (!st.usable) GTEST_SKIP() << "CUDA backend unusable here: " << st.detail;
    backend_ = make_cuda_backend(BackendOptions{});
  }
  std::unique_ptr<Backend> backend_;
};

TEST_F(CudaDevice, ProbeLayoutEqualsHost) {
  const auto host = host_struct_layout();
  EXPECT_EQ(backend_->probe_struct_layout(), host);
}

TEST_F(CudaDevice, DescribesItself) {
  EXPECT_EQ(backend_->name(), "cuda");
  EXPECT_FALSE(backend_->device_description().empty());
  EXPECT_EQ(backend_->supported_layouts(),
            (1u << OCT_LAYOUT_EXHAUSTIVE) | (1u << OCT_LAYOUT_LINEAR) | (1u << OCT_LAYOUT_HASH));
  EXPECT_EQ(backend_->supported_traversals(), 1u << OCT_TRAVERSAL_BFS);
  const auto lines = cuda_info_lines();
  ASSERT_GE(lines.size(), 2u);
  EXPECT_NE(lines[1].find("compute capability"), std::string::npos) << lines[1];
}

TEST_F(CudaDevice, TracesKnownHits) {
  auto ds = backend_->upload(tiny_scene(true));
  const std::vector<OctRay> rays = {ray(0, 0, 5, 0, 0, -1), ray(3, 0, 5, 0, 0, -1),
                                    ray(10, 10, 5, 0, 0, -1), ray(0, 0, 5, 0, 0, 1)};
  std::vector<OctHit> hits;
  const RenderTimings t = backend_->trace(*ds, rays, hits);
  ASSERT_EQ(hits.size(), rays.size());
  EXPECT_EQ(hits[0].prim, 0);
  EXPECT_FLOAT_EQ(hits[0].t, 5.0f);
  EXPECT_EQ(hits[1].prim, 1);
  EXPECT_FLOAT_EQ(hits[1].t, 4.5f);
  EXPECT_EQ(hits[2].prim, -1);
  EXPECT_TRUE(std::isinf(hits[2].t));
  EXPECT_EQ(hits[3].prim, -1);
  EXPECT_GE(t.kernel_ms, 0.0);

  auto tbb = create_backend("tbb");
  auto tds = tbb->upload(tiny_scene(true));
  std::vector<OctHit> ref;
  tbb->trace(*tds, rays, ref);
  for (std::size_t i = 0; i < rays.size(); ++i) {
    EXPECT_EQ(hits[i].prim, ref[i].prim) << "ray " << i;
    EXPECT_EQ(hits[i].t, ref[i].t) << "ray " << i;
  }
}

TEST_F(CudaDevice, RendersKnownHit) {
  auto ds = backend_->upload(tiny_scene(false));  // triangles only: a triangles-only variant
  const FrameParams frame = tiny_frame(16, 16);
  std::vector<OctPixel> pixels;
  const RenderTimings t = backend_->render(*ds, frame, pixels);
  ASSERT_EQ(pixels.size(), 256u);
  const OctPixel& centre = pixels[8 * 16 + 8];
  EXPECT_EQ(centre.hit.prim, 0);
  EXPECT_NEAR(centre.hit.t, 5.0f, 0.05f);
  EXPECT_EQ(centre.rays_primary, 1u);
  EXPECT_GT(centre.color.x, 0.1f);
  const OctPixel& corner = pixels[0];
  EXPECT_EQ(corner.hit.prim, -1);
  EXPECT_FLOAT_EQ(corner.color.x, 0.25f);
  EXPECT_FLOAT_EQ(corner.color.y, 0.5f);
  EXPECT_FLOAT_EQ(corner.color.z, 0.75f);
  EXPECT_GE(t.kernel_ms, 0.0);  // a sanity check; elapsed time is never asserted (DESIGN.md 8)
}

TEST_F(CudaDevice, BlockShapeDoesNotChangeTheImage) {
  BackendOptions o;
  o.block_x = 32;
  o.block_y = 4;
  auto other = make_cuda_backend(o);
  const PreparedScene scene = tiny_scene(true);
  auto a = backend_->upload(scene);
  auto b = other->upload(scene);
  const FrameParams frame = tiny_frame(37, 23);  // not a multiple of either block
  std::vector<OctPixel> pa, pb;
  backend_->render(*a, frame, pa);
  other->render(*b, frame, pb);
  ASSERT_EQ(pa.size(), pb.size());
  for (std::size_t i = 0; i < pa.size(); ++i) {
    EXPECT_EQ(pa[i].hit.prim, pb[i].hit.prim) << "pixel " << i;
    EXPECT_EQ(pa[i].color.x, pb[i].color.x) << "pixel " << i;
  }
}

TEST_F(CudaDevice, EveryLayoutMatchesTbb) {
  const Scene scene = load_scene("builtin:sphere:2");
  auto tbb = create_backend("tbb");
  const Camera cam = scene.camera ? *scene.camera : default_camera_for(scene.bounds());
  const FrameParams frame = make_frame(cam, scene.lights, scene.background, 32, 32);
  for (Layout layout : all_layouts()) {
    PipelineOptions o;
    o.layout = layout;
    o.octree.max_depth = 4;
    const PreparedRun run = prepare_run(scene, o);
    auto ds = backend_->upload(run.prepared);
    auto tds = tbb->upload(run.prepared);
    std::vector<OctPixel> a, b;
    backend_->render(*ds, frame, a);
    tbb->render(*tds, frame, b);
    ASSERT_EQ(a.size(), b.size());
    std::size_t hit = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
      hit += a[i].hit.prim >= 0;
      EXPECT_EQ(a[i].hit.prim, b[i].hit.prim) << layout_name(layout) << " pixel " << i;
      // Both backends round alike (no contraction, IEEE division and sqrt), so t agrees to the
      // last bits; FLOAT_EQ allows 4 ulps so that this test is not where a rounding change shows.
      if (a[i].hit.prim >= 0)
        EXPECT_FLOAT_EQ(a[i].hit.t, b[i].hit.t) << layout_name(layout) << " pixel " << i;
    }
    EXPECT_GT(hit, a.size() / 10) << layout_name(layout);
  }
}

// The interop path's device half (the viewer's half needs an OpenGL context on the GPU,
// tests/test_cli_view.cpp): render_display into device memory gives the bytes to_srgb8 makes of
// render()'s pixels, alpha 255, and ray counts equal to the pixels' sums.
TEST_F(CudaDevice, RenderDisplayIsTheHostConversionOfRender) {
  ASSERT_TRUE(backend_->renders_display_to_device());
  const PreparedScene scene = tiny_scene(true);
  auto ds = backend_->upload(scene);
  FrameParams frame = tiny_frame(37, 23);  // not a multiple of the display kernel's blocks
  frame.frame.background = float4{0.0f, 0.0031308f, 2.0f, 0.0f};  // both sRGB branches, clamp
  std::vector<OctPixel> pixels;
  backend_->render(*ds, frame, pixels);
  cuda_detail::DeviceBuffer rgba;
  rgba.reserve(pixels.size() * 4, "rgba");
  RayCounts rays;
  backend_->render_display(*ds, frame, rgba.get(), rgba.capacity(), rays);
  std::vector<std::uint8_t> got(pixels.size() * 4);
  rgba.download(got.data(), got.size(), "rgba");
  std::size_t wrong = 0;
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    const std::uint8_t want[4] = {to_srgb8(pixels[i].color.x), to_srgb8(pixels[i].color.y),
                                  to_srgb8(pixels[i].color.z), 255};
    for (int c = 0; c < 4; ++c)
      if (got[4 * i + c] != want[c] && ++wrong < 5)
        ADD_FAILURE() << "pixel " << i << " channel " << c << ": " << int(got[4 * i + c])
                      << " != " << int(want[c]);
  }
  EXPECT_EQ(wrong, 0u);
  const RayCounts host = count_rays(pixels);
  EXPECT_EQ(rays.primary, host.primary);
  EXPECT_EQ(rays.shadow, host.shadow);
  EXPECT_EQ(rays.reflection, host.reflection);
  EXPECT_EQ(rays.refraction, host.refraction);
  EXPECT_EQ(rays.primary, pixels.size());
}

TEST_F(CudaDevice, RenderDisplayRefusesHostMemoryAndShortBuffers) {
  auto ds = backend_->upload(tiny_scene(false));
  const FrameParams frame = tiny_frame(8, 8);
  RayCounts rays;
  std::vector<std::uint8_t> host(8 * 8 * 4);
  try {
    backend_->render_display(*ds, frame, host.data(), host.size(), rays);
    ADD_FAILURE() << "a host pointer was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("not memory of CUDA device"), std::string::npos)
        << e.what();
  }
  cuda_detail::DeviceBuffer small;
  small.reserve(8 * 8 * 4 - 1, "rgba");
  EXPECT_THROW(backend_->render_display(*ds, frame, small.get(), 8 * 8 * 4 - 1, rays), Error);
}

TEST_F(CudaDevice, RefusesForeignScene) {
  auto tbb = create_backend("tbb");
  auto tds = tbb->upload(tiny_scene(false));
  std::vector<OctPixel> pixels;
  EXPECT_THROW(backend_->render(*tds, tiny_frame(8, 8), pixels), Error);
}

TEST_F(CudaDevice, RejectsUnknownDevice) {
  BackendOptions o;
  o.device = "no-such-gpu-name";
  EXPECT_THROW((void)make_cuda_backend(o), OptionError);
  o.device = "999";
  EXPECT_THROW((void)make_cuda_backend(o), OptionError);
}

}  // namespace
}  // namespace octrace
