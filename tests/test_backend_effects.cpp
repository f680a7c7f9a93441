// Analytic checks of the Whitted effects through every backend and layout (docs/shading.md): a
// floor point under an occluder is lit by the ambient term only while one beside it is lit by the
// light, and a mirror floor shows a sphere at its mirrored position. Pixels are found by projecting
// world points with docs/camera.md's convention.
#include <gtest/gtest.h>

#include <cmath>
#include <tuple>

#include "backend_or_skip.h"
#include "octrace/error.h"
#include "octrace/pipeline.h"
#include "octrace/registry.h"
#include "octrace/scenes.h"

namespace octrace {
namespace {

void add_quad(Scene& s, glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 d, std::uint32_t m) {
  const auto i = static_cast<std::uint32_t>(s.vertices.size());
  for (const glm::vec3& v : {a, b, c, d}) s.vertices.push_back(v);
  s.triangles.push_back(Triangle{{i, i + 1, i + 2}, m});
  s.triangles.push_back(Triangle{{i, i + 2, i + 3}, m});
}

// The pixel whose centre ray passes closest to world point p (docs/camera.md inverted).
std::size_t pixel_of(const FrameParams& fp, glm::vec3 p) {
  const OctFrame& f = fp.frame;
  const glm::vec3 eye(f.eye.x, f.eye.y, f.eye.z), fwd(f.forward.x, f.forward.y, f.forward.z),
      right(f.right.x, f.right.y, f.right.z), up(f.up.x, f.up.y, f.up.z);
  const glm::vec3 d = p - eye;
  const float sx = glm::dot(d, right) / glm::dot(d, fwd), sy = glm::dot(d, up) / glm::dot(d, fwd);
  const float x = (sx / f.scale_x + 1.0f) * 0.5f * static_cast<float>(f.width) - 0.5f;
  const float y = (1.0f - sy / f.scale_y) * 0.5f * static_cast<float>(f.height) - 0.5f;
  const auto xi = static_cast<std::size_t>(std::lround(x)),
             yi = static_cast<std::size_t>(std::lround(y));
  EXPECT_LT(xi, f.width);
  EXPECT_LT(yi, f.height);
  return yi * f.width + xi;
}

using Param = std::tuple<std::string, Layout>;

class Effects : public testing::TestWithParam<Param> {
 protected:
  void SetUp() override{OCT_BACKEND_OR_SKIP(
      backend_, std::get<0>(GetParam()))} std::vector<OctPixel> render(const Scene& s,
                                                                       const FrameParams& f) {
    PipelineOptions o;
    o.layout = std::get<1>(GetParam());
    o.octree.max_depth = 5;
    o.octree.max_prims_per_leaf = 4;
    const PreparedRun run = prepare_run(s, o);
    auto ds = backend_->upload(run.prepared);
    std::vector<OctPixel> px;
    backend_->render(*ds, f, px);
    return px;
  }
  std::unique_ptr<Backend> backend_;
};

TEST_P(Effects, PointUnderAnOccluderIsDarkAndOneBesideItIsLit) {
  Scene s;
  s.source = "occluder";
  Material floor;
  floor.ambient = glm::vec3(0.1f);
  floor.diffuse = glm::vec3(0.8f);
  floor.specular = glm::vec3(0.0f);
  const std::uint32_t m = s.add_material(floor);
  add_quad(s, {-4, 0, 4}, {4, 0, 4}, {4, 0, -4}, {-4, 0, -4}, m);  // floor, up
  add_quad(s, {-0.6f, 1, -0.6f}, {-0.6f, 1, 0.6f}, {0.6f, 1, 0.6f}, {0.6f, 1, -0.6f}, m);  // roof
  s.lights.push_back(PointLight{{0.0f, 3.0f, 0.0f}, glm::vec3(1.0f)});
  s.validate();
  ASSERT_TRUE(s.features() & OCT_FEATURE_SHADOWS);
  // From below the roof's height, so the camera sees the floor under it.
  const FrameParams f = make_frame(Camera{{0.0f, 0.4f, 4.0f}, {0.0f, 0.0f, 0.0f}, {0, 1, 0}, 60.0f},
                                   s.lights, glm::vec3(0.0f), 64, 64);
  const std::vector<OctPixel> px = render(s, f);
  const OctPixel& under = px[pixel_of(f, {0.0f, 0.0f, 0.0f})];
  const OctPixel& beside = px[pixel_of(f, {1.6f, 0.0f, 0.0f})];
  ASSERT_GE(under.hit.prim, 0);
  ASSERT_LT(under.hit.prim, 2) << "the floor, not the roof";
  ASSERT_LT(beside.hit.prim, 2);
  EXPECT_FLOAT_EQ(under.color.x, 0.1f) << "ambient only under the roof";
  EXPECT_GT(beside.color.x, 0.3f) << "lit beside it";
  EXPECT_EQ(under.rays_shadow, 1u);
  EXPECT_EQ(beside.rays_shadow, 1u);
}

TEST_P(Effects, MirrorShowsTheSphereAtItsMirroredPosition) {
  Scene s;
  s.source = "mirror floor";
  Material mirror;
  mirror.ambient = glm::vec3(0.0f);
  mirror.diffuse = glm::vec3(0.0f);
  mirror.specular = glm::vec3(0.0f);
  mirror.reflectivity = 1.0f;
  Material red;
  red.name = "red";
  red.ambient = glm::vec3(0.6f, 0.0f, 0.0f);
  red.diffuse = glm::vec3(0.0f);
  red.specular = glm::vec3(0.0f);
  add_quad(s, {-6, 0, 6}, {6, 0, 6}, {6, 0, -6}, {-6, 0, -6}, s.add_material(mirror));
  s.spheres.push_back(Sphere{{0.0f, 1.0f, 0.0f}, 0.4f, s.add_material(red)});
  s.validate();
  ASSERT_TRUE(s.features() & OCT_FEATURE_REFLECTION);
  const FrameParams f = make_frame(Camera{{0.0f, 1.0f, 5.0f}, {0.0f, 0.0f, 0.0f}, {0, 1, 0}, 50.0f},
                                   s.lights, glm::vec3(0.0f, 0.0f, 0.2f), 64, 64);
  const std::vector<OctPixel> px = render(s, f);
  // The mirror image of the sphere's centre is (0, -1, 0); the ray to it meets the floor first.
  const OctPixel& image = px[pixel_of(f, {0.0f, -1.0f, 0.0f})];
  EXPECT_LT(image.hit.prim, 2) << "the floor is what the ray hits";
  EXPECT_EQ(image.rays_reflection, 1u);
  EXPECT_FLOAT_EQ(image.color.x, 0.6f) << "the sphere's red, seen in the mirror";
  EXPECT_FLOAT_EQ(image.color.z, 0.0f);
  // Beside the image the mirror shows the background.
  const OctPixel& beside = px[pixel_of(f, {1.5f, -1.0f, 0.0f})];
  EXPECT_FLOAT_EQ(beside.color.z, 0.2f);
  EXPECT_FLOAT_EQ(beside.color.x, 0.0f);
  // The sphere seen directly is red too, and traces no reflection ray.
  const OctPixel& direct = px[pixel_of(f, {0.0f, 1.0f, 0.0f})];
  EXPECT_EQ(direct.hit.prim, 2);
  EXPECT_EQ(direct.rays_reflection, 0u);
}

TEST_P(Effects, DefaultSceneTracesEveryRayTypeAndAPlainSceneNone) {
  const Scene full = load_scene("builtin:default");
  ASSERT_EQ(full.features(), OCT_FEATURE_ALL);
  const Camera cam = *full.camera;
  const std::vector<OctPixel> px =
      render(full, make_frame(cam, full.lights, full.background, 40, 40));
  const RayCounts all = count_rays(px);
  EXPECT_GT(all.shadow, 0u);
  EXPECT_GT(all.reflection, 0u);
  EXPECT_GT(all.refraction, 0u);
  // The room has lights but no mirror or glass; without its lights it has no shadow rays either.
  Scene room = load_scene("builtin:room");
  for (int with_lights = 1; with_lights >= 0; --with_lights) {
    if (!with_lights) room.lights.clear();
    const std::vector<OctPixel> rp =
        render(room, make_frame(*room.camera, room.lights, room.background, 40, 40));
    const RayCounts c = count_rays(rp);
    EXPECT_EQ(c.reflection, 0u);
    EXPECT_EQ(c.refraction, 0u);
    if (with_lights)
      EXPECT_GT(c.shadow, 0u);
    else
      EXPECT_EQ(c.shadow, 0u);
  }
}

INSTANTIATE_TEST_SUITE_P(AllBackends, Effects,
                         testing::Combine(testing::Values("tbb", "opencl", "cuda"),
                                          testing::Values(Layout::Exhaustive, Layout::Linear,
                                                          Layout::Hash)),
                         [](const testing::TestParamInfo<Param>& i) {
                           return std::get<0>(i.param) + "_" + layout_name(std::get<1>(i.param));
                         });

}  // namespace
}  // namespace octrace
