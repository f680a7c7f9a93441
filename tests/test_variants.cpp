// Specialised kernel variants against the generic one (DESIGN.md section 6), over every backend x
// layout. The scenes ask for different, partial feature sets, so each upload picks a variant whose
// OCT_HAS_FEATURE tests are compile-time constants (or, on OpenCL, a program built for the exact
// mask), while PipelineOptions::features = OCT_FEATURE_ALL forces the generic variant on the same
// scene. The test asserts that the two uploads really run different variants, then that they agree
// bit for bit; it names no variant, since the set of compiled variants is the backends' choice.
#include <gtest/gtest.h>

#include <cstring>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "backend_or_skip.h"
#include "octrace/error.h"
#include "octrace/pipeline.h"
#include "octrace/registry.h"
#include "octrace/scenes.h"

namespace octrace {
namespace {

Scene framed(Scene s) {
  if (!s.camera) s.camera = default_camera_for(s.bounds());
  return s;
}

Scene without_specular(Scene s) {
  for (Material& m : s.materials) m.specular = glm::vec3(0.0f);
  return s;
}

Scene lit(Scene s) {
  if (s.lights.empty()) s.lights.push_back(default_light_for(s.bounds()));
  return s;
}

// The room's matte walls around three matte spheres: both primitive kinds, Phong highlights and a
// light, but no mirror or glass.
Scene mixed_matte() {
  Scene s = make_room();
  s.source = "room with matte spheres";
  Material m;
  m.name = "matte_ball";
  m.diffuse = {0.3f, 0.5f, 0.8f};
  m.ambient = m.diffuse * 0.1f;
  const std::uint32_t mat = s.add_material(m);
  s.spheres.push_back(Sphere{{-0.45f, 0.3f, 0.1f}, 0.3f, mat});
  s.spheres.push_back(Sphere{{0.4f, 0.25f, -0.3f}, 0.25f, mat});
  s.spheres.push_back(Sphere{{0.0f, 1.2f, -0.5f}, 0.2f, mat});
  s.validate();
  return s;
}

// The room with a mirror on its back wall: triangles, shadows, highlights and reflection.
Scene mirror_only() {
  Scene s = make_room();
  s.source = "room with a mirror";
  Material m;
  m.name = "mirror";
  m.diffuse = glm::vec3(0.05f);
  m.reflectivity = 0.85f;
  const std::uint32_t mat = s.add_material(m);
  const auto a = static_cast<std::uint32_t>(s.vertices.size());
  for (const glm::vec3& v : {glm::vec3(-0.6f, 0.3f, -0.98f), glm::vec3(0.6f, 0.3f, -0.98f),
                             glm::vec3(0.6f, 1.5f, -0.98f), glm::vec3(-0.6f, 1.5f, -0.98f)})
    s.vertices.push_back(v);
  s.triangles.push_back(Triangle{{a, a + 1, a + 2}, mat});
  s.triangles.push_back(Triangle{{a, a + 2, a + 3}, mat});
  s.validate();
  return s;
}

// The room with a glass ball: both primitive kinds, shadows, highlights and refraction.
Scene glass_only() {
  Scene s = make_room();
  s.source = "room with a glass ball";
  Material g;
  g.name = "glass";
  g.diffuse = glm::vec3(0.02f);
  g.ambient = glm::vec3(0.0f);
  g.transparency = 0.9f;
  g.ior = 1.5f;
  s.spheres.push_back(Sphere{{0.0f, 0.5f, 0.0f}, 0.45f, s.add_material(g)});
  s.validate();
  return s;
}

struct VariantCase {
  std::string name;
  std::function<Scene()> make;
  // False only where no backend need specialise: a scene with both primitive kinds may run the
  // generic variant when no compiled variant covers it (OpenCL always specialises). Then the
  // comparison would be the generic kernel with itself, and the test skips saying so.
  bool specialisation_required;
};

const std::vector<VariantCase>& cases() {
  static const std::vector<VariantCase> c = {
      // triangles | specular: a bare mesh, no light
      {"mesh_unlit", [] { return framed(make_subdivided_sphere(2)); }, true},
      // triangles | specular | shadows
      {"sphere3_lit", [] { return load_scene("builtin:sphere:3"); }, true},
      // triangles | shadows: a lit mesh whose materials have no highlight
      {"boxes_matte",
       [] {
         Scene s = lit(without_specular(make_boxes()));
         s.camera = Camera{{0.0f, 3.0f, 4.5f}, {0.0f, 0.4f, 0.0f}, {0.0f, 1.0f, 0.0f}, 50.0f};
         return s;
       },
       true},
      // spheres | specular | shadows
      {"points500", [] { return load_scene("builtin:points:500:3"); }, true},
      // spheres only: no light, no highlight
      {"points_matte_unlit", [] { return framed(without_specular(make_thesis_points(300, 5))); },
       true},
      // triangles | spheres | specular | shadows
      {"mixed_matte", [] { return mixed_matte(); }, true},
      // triangles | specular | shadows | reflection
      {"mirror_only", [] { return mirror_only(); }, true},
      // triangles | spheres | specular | shadows | refraction
      {"glass_only", [] { return glass_only(); }, true},
  };
  return c;
}

TEST(VariantScenes, MasksArePartialAndDistinct) {
  std::vector<std::uint32_t> masks;
  for (const auto& c : cases()) {
    const std::uint32_t f = c.make().features();
    EXPECT_NE(f, OCT_FEATURE_ALL) << c.name;
    for (std::size_t i = 0; i < masks.size(); ++i)
      EXPECT_NE(f, masks[i]) << c.name << " asks for the same features as " << cases()[i].name;
    masks.push_back(f);
  }
}

using Param = std::tuple<std::string, Layout, std::size_t>;

std::string param_name(const testing::TestParamInfo<Param>& info) {
  return std::get<0>(info.param) + "_" + layout_name(std::get<1>(info.param)) + "_" +
         cases()[std::get<2>(info.param)].name;
}

std::vector<OctRay> random_rays(const Bounds& b, std::size_t n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f), sd(-1.0f, 1.0f);
  std::vector<OctRay> rays;
  for (std::size_t i = 0; i < n; ++i) {
    const glm::vec3 o = b.lo + (b.hi - b.lo) * glm::vec3(u(rng), u(rng), u(rng));
    glm::vec3 d(sd(rng), sd(rng), sd(rng));
    if (d == glm::vec3(0.0f)) d.x = 1.0f;
    rays.push_back(OctRay{float4{o.x, o.y, o.z, 0.0f}, float4{d.x, d.y, d.z, INFINITY}});
  }
  return rays;
}

class SpecialisedVariant : public testing::TestWithParam<Param> {};

TEST_P(SpecialisedVariant, RendersAndTracesBitIdenticallyToGeneric) {
  const auto& [backend_name, layout, index] = GetParam();
  const VariantCase& c = cases()[index];
  std::unique_ptr<Backend> backend;
  OCT_BACKEND_OR_SKIP(backend, backend_name)
  const Scene scene = c.make();
  // (a) The scene asks for less than everything, so a specialised variant can exist at all.
  ASSERT_NE(scene.features(), OCT_FEATURE_ALL) << c.name;

  PipelineOptions o;
  o.layout = layout;
  o.octree.max_prims_per_leaf = scene.triangles.empty() ? 1 : 8;
  const PreparedRun special = prepare_run(scene, o);
  o.features = OCT_FEATURE_ALL;
  const PreparedRun generic = prepare_run(scene, o);
  auto sds = backend->upload(special.prepared);
  auto gds = backend->upload(generic.prepared);
  EXPECT_EQ(sds->info.features, scene.features());
  EXPECT_EQ(gds->info.features, OCT_FEATURE_ALL);

  // (b) Different variants, or the comparison below is the generic kernel with itself.
  if (sds->variant == gds->variant && !c.specialisation_required)
    GTEST_SKIP() << backend_name << " has no variant for features 0x" << std::hex
                 << scene.features() << " short of the generic one (" << gds->variant
                 << "), so there is nothing to compare";
  ASSERT_NE(sds->variant, gds->variant)
      << c.name << " (features 0x" << std::hex << scene.features() << ") runs the generic variant";

  // (c) Bit-identical pixels (colour, hit, counters) and hits.
  const FrameParams frame = make_frame(*scene.camera, scene.lights, scene.background, 64, 64);
  std::vector<OctPixel> a, b;
  backend->render(*sds, frame, a);
  backend->render(*gds, frame, b);
  ASSERT_EQ(a.size(), b.size());
  std::size_t differ = 0, hit = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    hit += a[i].hit.prim >= 0;
    if (std::memcmp(&a[i], &b[i], sizeof(OctPixel)) == 0) continue;
    if (++differ <= 5)
      ADD_FAILURE() << "pixel " << i << ": " << sds->variant << " prim " << a[i].hit.prim << " t "
                    << a[i].hit.t << " rgb " << a[i].color.x << " " << a[i].color.y << " "
                    << a[i].color.z << "; " << gds->variant << " prim " << b[i].hit.prim << " t "
                    << b[i].hit.t << " rgb " << b[i].color.x << " " << b[i].color.y << " "
                    << b[i].color.z;
  }
  EXPECT_EQ(differ, 0u) << "pixels of " << a.size() << " differ";
  EXPECT_GT(hit, a.size() / 10) << "the scene is barely in view; the test would prove little";

  const std::vector<OctRay> rays =
      random_rays(scene.bounds(), 2048, static_cast<std::uint32_t>(index));
  std::vector<OctHit> ha, hb;
  backend->trace(*sds, rays, ha);
  backend->trace(*gds, rays, hb);
  ASSERT_EQ(ha.size(), hb.size());
  differ = 0;
  for (std::size_t i = 0; i < ha.size(); ++i)
    if (std::memcmp(&ha[i], &hb[i], sizeof(OctHit)) != 0 && ++differ <= 5)
      ADD_FAILURE() << "ray " << i << ": prim " << ha[i].prim << " t " << ha[i].t << " against "
                    << hb[i].prim << " t " << hb[i].t;
  EXPECT_EQ(differ, 0u) << "hits of " << ha.size() << " differ";
}

std::vector<std::size_t> case_indices() {
  std::vector<std::size_t> v(cases().size());
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = i;
  return v;
}

INSTANTIATE_TEST_SUITE_P(AllBackends, SpecialisedVariant,
                         testing::Combine(testing::Values("tbb", "opencl", "cuda"),
                                          testing::Values(Layout::Exhaustive, Layout::Linear,
                                                          Layout::Hash),
                                          testing::ValuesIn(case_indices())),
                         param_name);

}  // namespace
}  // namespace octrace
