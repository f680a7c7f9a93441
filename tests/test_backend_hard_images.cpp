// Hard cases of the numerics survey (../shared/reference/numerics.md section 7) judged on rendered
// images, on every backend and through every layout and traversal: the default scene translated
// (case 18) and scaled (19) against itself in place, refraction near the critical angle (20) and
// the bounce cap between parallel mirrors (21); and garbage geometry handed to the builder
// through the programmatic path, which skips Scene::validate (15).
#include <gtest/gtest.h>

#include <cmath>
#include <glm/gtc/matrix_transform.hpp>
#include <memory>
#include <random>

#include "backend_or_skip.h"
#include "octrace/error.h"
#include "octrace/host_kernel.h"
#include "octrace/image_io.h"
#include "octrace/pipeline.h"
#include "octrace/reference.h"
#include "octrace/reference_image.h"
#include "octrace/registry.h"
#include "octrace/scenes.h"
#include "test_support.h"

namespace octrace {
namespace {

using Param = test::BackendPairing;

class HardImages : public testing::TestWithParam<Param> {
 protected:
  void SetUp() override{OCT_BACKEND_OR_SKIP(
      backend_, std::get<0>(GetParam()))} std::vector<OctPixel> render(const Scene& s,
                                                                       const FrameParams& frame) {
    PipelineOptions o;
    o.layout = std::get<1>(GetParam());
    o.traversal = std::get<2>(GetParam());
    o.octree.max_depth = 6;
    o.octree.max_prims_per_leaf = 8;
    const PreparedRun run = prepare_run(s, o);
    auto ds = backend_->upload(run.prepared);
    std::vector<OctPixel> px;
    backend_->render(*ds, frame, px);
    return px;
  }
  std::unique_ptr<Backend> backend_;
};

// Pixels whose colour differs from `ref`'s by more than 0.05 in some channel.
std::size_t off_pixels(const std::vector<OctPixel>& ref, const std::vector<OctPixel>& px) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < px.size(); ++i)
    n += std::abs(px[i].color.x - ref[i].color.x) > 0.05f ||
         std::abs(px[i].color.y - ref[i].color.y) > 0.05f ||
         std::abs(px[i].color.z - ref[i].color.z) > 0.05f;
  return n;
}

std::size_t nan_pixels(const std::vector<OctPixel>& px) {
  std::size_t n = 0;
  for (const OctPixel& p : px)
    n += std::isnan(p.color.x) || std::isnan(p.color.y) || std::isnan(p.color.z);
  return n;
}

// The scene, its camera and its lights under p -> scale * p + shift.
Scene transformed(const Scene& in, float scale, glm::vec3 shift) {
  const glm::mat4 xf = glm::scale(glm::translate(glm::mat4(1.0f), shift), glm::vec3(scale));
  Scene s;
  s.append(in, xf);  // lights included
  s.background = in.background;
  Camera c = *in.camera;
  c.eye = scale * c.eye + shift;
  c.target = scale * c.target + shift;
  s.camera = c;
  return s;
}

FrameParams frame_of(const Scene& s, std::uint32_t size) {
  return make_frame(*s.camera, s.lights, s.background, size, size);
}

// Cases 18 and 19: the default scene (triangles, spheres, shadows, a mirror, glass) moved by T and
// scaled by S with its camera and lights renders the image it renders in place: PSNR >= 40 dB for
// T <= 1e3 and >= 45 dB for S from 1e-4 to 1e4; for the larger T, where the float spacing of the
// coordinates is 1e-3 to 1e-2, no NaN and the PSNR printed.
TEST_P(HardImages, TranslatedAndScaledScenesRenderAsInPlace) {
  // At 48x48 one pixel that flips between a sphere and what lies behind it costs about 44 dB alone.
  constexpr std::uint32_t kSize = 96;
  const Scene base = load_scene("builtin:default");
  const std::vector<OctPixel> home = render(base, frame_of(base, kSize));
  ASSERT_EQ(nan_pixels(home), 0u);
  const glm::vec3 dir(1.0f, -0.3f, 0.7f);
  for (const float t : {1e3f, 1e4f, 1e5f}) {
    const Scene s = transformed(base, 1.0f, t * dir);
    const std::vector<OctPixel> px = render(s, frame_of(s, kSize));
    const double psnr = image_psnr(home, px);
    std::printf("T %g: PSNR %.1f dB against T = 0, %zu of %zu pixels off by > 0.05\n", t, psnr,
                off_pixels(home, px), px.size());
    RecordProperty("psnr_T_" + std::to_string(static_cast<int>(t)), std::to_string(psnr));
    EXPECT_EQ(nan_pixels(px), 0u) << "T " << t;
    if (t <= 1e3f) EXPECT_GE(psnr, 40.0) << "T " << t;
  }
  for (const float sc : {1e-4f, 1e-3f, 1e-2f, 1e2f, 1e4f}) {
    const Scene s = transformed(base, sc, glm::vec3(0.0f));
    const std::vector<OctPixel> px = render(s, frame_of(s, kSize));
    const double psnr = image_psnr(home, px);
    std::printf("S %g: PSNR %.1f dB against S = 1, %zu of %zu pixels off by > 0.05\n", sc, psnr,
                off_pixels(home, px), px.size());
    EXPECT_EQ(nan_pixels(px), 0u) << "S " << sc;
    RecordProperty("psnr_S_" + std::to_string(sc), std::to_string(psnr));
    // S = 1e-4 failed here (39.6 dB: 10 ceiling pixels beside the lamp panel lost its shadow)
    // until the watertight test's t error bound was made independent of the length of the ray's
    // direction (geom/triangle.h, docs/accuracy.md): shadow rays 3e-5 long refused the panel.
    EXPECT_GE(psnr, 45.0) << "S " << sc;
  }
}

// Case 20, the kernel's own functions on the host: at incidence angles within 1e-7 (relative) of
// the critical angle from inside glass (eta 1.5), the Fresnel reflectance is a number in [0, 1],
// it is 1 with cos_t 0 beyond the critical angle (total internal reflection), and below it the
// transmittance computed independently from the same cosines (the Fresnel t coefficients, not
// 1 - R) makes R + T = 1 within 1e-6; the refracted direction has no NaN and is a unit vector.
TEST(HardCaseRefraction, FresnelNearTheCriticalAngle) {
  const float eta = 1.5f;
  std::size_t tir = 0, through = 0;
  for (int k = -200; k <= 200; ++k) {
    const double sin_i = (1.0 / 1.5) * (1.0 + k * 1e-7);
    const float cos_i = static_cast<float>(std::sqrt(1.0 - sin_i * sin_i));
    float cos_t = -1.0f;
    const float r = fresnel_dielectric(cos_i, eta, &cos_t);
    ASSERT_FALSE(std::isnan(r)) << "k " << k;
    ASSERT_FALSE(std::isnan(cos_t)) << "k " << k;
    EXPECT_GE(r, 0.0f);
    EXPECT_LE(r, 1.0f);
    if (cos_t == 0.0f) {
      ++tir;
      EXPECT_EQ(r, 1.0f) << "k " << k << ": no transmitted ray, yet not all is reflected";
      continue;
    }
    ++through;
    const double a = eta * static_cast<double>(cos_i), b = cos_t;
    const double c = cos_i, d = eta * static_cast<double>(cos_t);
    const double ts = 4.0 * a * b / ((a + b) * (a + b)), tp = 4.0 * c * d / ((c + d) * (c + d));
    EXPECT_NEAR(r + 0.5 * (ts + tp), 1.0, 1e-6) << "k " << k;
    // A direction in the xz plane hitting a surface whose normal is +z, from the glass side.
    const float sin_f = std::sqrt(std::max(0.0f, 1.0f - cos_i * cos_i));
    const OctVec3 dir = vec3_make(sin_f, 0.0f, -cos_i), n = vec3_make(0.0f, 0.0f, 1.0f);
    const OctVec3 t = refract_direction(dir, n, eta, cos_i, cos_t);
    ASSERT_FALSE(std::isnan(t.x) || std::isnan(t.y) || std::isnan(t.z)) << "k " << k;
    EXPECT_NEAR(vec3_dot(t, t), 1.0f, 1e-5f) << "k " << k;
  }
  RecordProperty("total_internal_reflections", static_cast<int>(tir));
  EXPECT_GT(tir, 100u);
  EXPECT_GT(through, 100u);
}

// Case 20 on the backends: a glass ball and a tilted glass cube (IOR 1.5) seen whole, so that
// rays meet their surfaces at every angle up to grazing and, inside the cube, beyond the critical
// angle: no NaN pixel, and the image of the double-precision reference.
TEST_P(HardImages, GlassHasNoNaNAndMatchesTheReference) {
  Scene s;
  Material glass;
  glass.transparency = 0.95f;
  glass.ior = 1.5f;
  glass.diffuse = glm::vec3(0.1f);
  Material floor;
  s.materials = {glass, floor};
  s.spheres.push_back(Sphere{{-1.1f, 0.0f, 0.0f}, 1.0f, 0});
  s.spheres.push_back(Sphere{{0.0f, -101.5f, 0.0f}, 100.0f, 1});
  // A ray entering a sphere meets its far side at the angle it entered with, below the critical
  // one, so only the tilted cube's faces totally reflect.
  glm::mat4 xf = glm::translate(glm::mat4(1.0f), glm::vec3(1.1f, 0.0f, 0.0f));
  xf = glm::rotate(glm::rotate(xf, 0.6f, glm::vec3(0, 1, 0)), 0.4f, glm::vec3(1, 0, 0));
  s.append(make_box(glm::vec3(-0.7f), glm::vec3(0.7f)), xf, 0u);
  s.lights.push_back(PointLight{{2.0f, 4.0f, 3.0f}, glm::vec3(1.0f)});
  s.camera = Camera{{0.0f, 0.3f, 4.0f}, {0.0f, 0.0f, 0.0f}, {0.0f, 1.0f, 0.0f}, 35.0f};
  s.validate();
  FrameParams frame = frame_of(s, 40);
  frame.frame.max_bounces = 12;
  const std::vector<OctPixel> px = render(s, frame);
  EXPECT_EQ(nan_pixels(px), 0u);
  std::size_t refracted = 0;
  for (const OctPixel& p : px) refracted += p.rays_refraction > 0;
  EXPECT_GT(refracted, px.size() / 8) << "too few pixels see refraction";
  const RefImage ref = reference_image(
      s, frame, RefShadeOptions{s.features(), frame.frame.max_bounces, frame.frame.min_weight});
  EXPECT_GE(image_psnr_rgb(ref.color, px), 40.0);
}

// Case 21: a camera between two parallel mirrors of reflectance 0.9, no lights, so every hit adds
// the ambient term Le and the path is a geometric series: L(d) = Le (1 - 0.9^(d+1)) / 0.1 for d
// bounces. The cap of OCT_MAX_BOUNCES_LIMIT (16) holds whatever the frame asks (64 gives what 16
// gives, with 16 reflection rays), and |L(d) - L(cap)| <= 0.9^(d+1) / 0.1 Le, the survey's bound.
TEST_P(HardImages, ParallelMirrorsConvergeAndTheCapHolds) {
  Scene s;
  Material mirror;
  mirror.reflectivity = 0.9f;
  mirror.specular = glm::vec3(0.0f);
  s.materials = {mirror};
  const float w = 1e3f;
  s.vertices = {{-w, -w, 0}, {w, -w, 0}, {w, w, 0}, {-w, w, 0},
                {-w, -w, 1}, {w, -w, 1}, {w, w, 1}, {-w, w, 1}};
  s.triangles = {Triangle{{0, 1, 2}, 0}, Triangle{{0, 2, 3}, 0}, Triangle{{4, 6, 5}, 0},
                 Triangle{{4, 7, 6}, 0}};
  s.camera = Camera{{0.0f, 0.0f, 0.5f}, {0.0f, 0.0f, 0.0f}, {0.0f, 1.0f, 0.0f}, 10.0f};
  s.validate();
  const double le = mirror.ambient.x;
  FrameParams frame = frame_of(s, 8);
  frame.frame.min_weight = 0.0f;
  auto at_depth = [&](std::uint32_t d) {
    frame.frame.max_bounces = d;
    return render(s, frame);
  };
  const std::uint32_t cap = OCT_MAX_BOUNCES_LIMIT;
  const std::vector<OctPixel> capped = at_depth(cap), asked = at_depth(64);
  for (std::size_t i = 0; i < capped.size(); ++i) {
    EXPECT_EQ(asked[i].rays_reflection, cap) << "pixel " << i;
    EXPECT_EQ(asked[i].color.x, capped[i].color.x) << "pixel " << i;
  }
  for (const std::uint32_t d : {0u, 1u, 2u, 4u, 8u, 12u, 16u}) {
    const std::vector<OctPixel> px = at_depth(d);
    const double series = le * (1.0 - std::pow(0.9, d + 1)) / 0.1;
    for (std::size_t i = 0; i < px.size(); ++i) {
      ASSERT_EQ(px[i].rays_reflection, d) << "pixel " << i;
      EXPECT_LE(std::abs(px[i].color.x - capped[i].color.x), std::pow(0.9, d + 1) / 0.1 * le)
          << "d " << d << " pixel " << i;
      EXPECT_NEAR(px[i].color.x, series, 1e-5) << "d " << d << " pixel " << i;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(AllBackends, HardImages, testing::ValuesIn(test::every_backend_pairing()),
                         test::backend_pairing_name);

// Case 15 on the programmatic path (a Scene filled in code and handed to prepare_run without
// Scene::validate; files are refused by the loaders with the file and line, test_scene_errors):
// NaN and infinite coordinates are refused with an Error by every layout's build, never a crash
// or a hang; huge finite coordinates (|x| > 1.844e18, beyond int64 after scaling) and denormals
// build and leave the rest of the mesh found exactly as without them.
std::vector<OctHit> trace_tbb(const Scene& s, Layout layout, const std::vector<OctRay>& rays) {
  std::unique_ptr<Backend> b = create_backend("tbb");
  PipelineOptions o;
  o.layout = layout;
  o.traversal = layout == Layout::Sparse ? Traversal::Ordered : Traversal::Bfs;
  const PreparedRun run = prepare_run(s, o);
  auto ds = b->upload(run.prepared);
  std::vector<OctHit> hits;
  b->trace(*ds, rays, hits);
  return hits;
}

TEST(HardCaseGarbage, NonFiniteCoordinatesAreRefusedOnEveryLayout) {
  for (const float bad : {std::nanf(""), INFINITY, -INFINITY}) {
    Scene s = make_subdivided_sphere(1);
    s.vertices[3].y = bad;
    for (const Layout layout : {Layout::Exhaustive, Layout::Linear, Layout::Hash, Layout::Sparse}) {
      PipelineOptions o;
      o.layout = layout;
      o.traversal = layout == Layout::Sparse ? Traversal::Ordered : Traversal::Bfs;
      EXPECT_THROW(prepare_run(s, o), Error) << layout_name(layout) << " with " << bad;
    }
    Scene sp;
    sp.materials = {Material{}};
    sp.spheres = {Sphere{{0, 0, 0}, 1, 0}, Sphere{{bad, 0, 0}, 1, 0}};
    EXPECT_THROW(prepare_run(sp, PipelineOptions{}), Error) << "sphere centre " << bad;
  }
}

TEST(HardCaseGarbage, HugeAndDenormalCoordinatesLeaveTheRestIntact) {
  const Scene clean = make_subdivided_sphere(2);
  const std::vector<OctRay> rays = test::probe_rays(clean, 4000, 15);
  for (const Layout layout : {Layout::Exhaustive, Layout::Linear, Layout::Hash, Layout::Sparse}) {
    const std::vector<OctHit> want = trace_tbb(clean, layout, rays);
    for (const float x : {2e18f, 1e30f, 3e38f, 1e-40f, -1e-45f}) {
      SCOPED_TRACE(std::string(layout_name(layout)) + " with a triangle at " + std::to_string(x));
      Scene s = clean;
      const auto b = static_cast<std::uint32_t>(s.vertices.size());
      s.vertices.insert(s.vertices.end(), {{x, x, x}, {x, 0.5f * x, x}, {x, x, 0.5f * x}});
      s.triangles.push_back(Triangle{{b, b + 1, b + 2}, 0});
      std::vector<OctHit> got;
      try {
        got = trace_tbb(s, layout, rays);
      } catch (const Error& e) {
        // A layout may refuse the scene (a linear tree too large), with a message, not a crash.
        std::printf("%s refused: %s\n", layout_name(layout), e.what());
        continue;
      }
      std::size_t differ = 0;
      for (std::size_t i = 0; i < rays.size(); ++i)
        differ += got[i].prim != want[i].prim || got[i].t != want[i].t;
      EXPECT_EQ(differ, 0u) << "of " << rays.size() << " rays";
    }
  }
}

}  // namespace
}  // namespace octrace
