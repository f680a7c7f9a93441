// Procedural scenes and the builtin SCENE specs: the thesis cloud exactly as specified, the
// icosphere's topology, boxes, the room, the default scene.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>
#include <string>
#include <tuple>

#include "octrace/error.h"
#include "octrace/kernel_types.h"
#include "octrace/prepared_scene.h"
#include "octrace/reference.h"
#include "octrace/scenes.h"
#include "test_support.h"

using namespace octrace;

namespace {

// The reference splitmix64, written out again here so that the test does not check the
// generator against itself.
std::uint64_t reference_splitmix(std::uint64_t& s) {
  s += 0x9E3779B97F4A7C15ull;
  std::uint64_t z = s;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

glm::vec3 normal_of(const Scene& s, const Triangle& t) {
  return glm::cross(s.vertices[t.v[1]] - s.vertices[t.v[0]],
                    s.vertices[t.v[2]] - s.vertices[t.v[0]]);
}

void expect_distinct_material_names(const Scene& s) {
  std::set<std::string> names;
  for (const auto& m : s.materials)
    EXPECT_TRUE(names.insert(m.name).second) << "duplicate material " << m.name;
}

const Material* material_named(const Scene& s, const std::string& name) {
  for (const auto& m : s.materials)
    if (m.name == name) return &m;
  return nullptr;
}

}  // namespace

TEST(SplitMix64, MatchesTheReferenceSequence) {
  // First outputs of splitmix64 from state 0, as published with the algorithm.
  SplitMix64 rng{0};
  EXPECT_EQ(rng.next(), 0xE220A8397B1DCDAFull);
  EXPECT_EQ(rng.next(), 0x6E789E6AA1B965F4ull);
  EXPECT_EQ(rng.next(), 0x06C45D188009454Full);
  SplitMix64 a{12345};
  std::uint64_t b = 12345;
  for (int i = 0; i < 100; ++i) EXPECT_EQ(a.next(), reference_splitmix(b));
}

TEST(ThesisPoints, GridSizeIsTheExactIntegerCeilingOfTheCubeRoot) {
  EXPECT_EQ(thesis_grid_size(1), 2u);   // 4 -> 2 (8)
  EXPECT_EQ(thesis_grid_size(2), 2u);   // 8 = 2^3 exactly
  EXPECT_EQ(thesis_grid_size(16), 4u);  // 64 = 4^3 exactly
  EXPECT_EQ(thesis_grid_size(17), 5u);
  EXPECT_EQ(thesis_grid_size(250), 10u);  // 1000 = 10^3 exactly
  EXPECT_EQ(thesis_grid_size(1000), 16u);
  EXPECT_EQ(thesis_grid_size(64000), 64u);  // 256000 -> 63^3 = 250047 < 256000 <= 262144
  // Every N up to 20000 and a few large ones against the definition.
  auto check = [](std::uint32_t n) {
    const std::uint64_t g = thesis_grid_size(n);
    EXPECT_GE(g * g * g, 4ull * n) << n;
    EXPECT_LT((g - 1) * (g - 1) * (g - 1), 4ull * n) << n;
  };
  for (std::uint32_t n = 1; n <= 20000; ++n) check(n);
  for (std::uint32_t n : {1000000u, max_thesis_points, 4294967295u}) check(n);
}

TEST(ThesisPoints, FirstCentresForSeedOneMatchAnIndependentComputation) {
  const std::uint32_t n = 1000;
  const std::uint64_t g = 16, cells = g * g * g;
  std::uint64_t state = 1;
  std::set<std::uint64_t> taken;
  std::vector<glm::vec3> expected;
  while (expected.size() < 8) {
    const std::uint64_t c = reference_splitmix(state) % cells;
    if (!taken.insert(c).second) continue;
    expected.emplace_back(float(c % g) + 0.5f, float((c / g) % g) + 0.5f,
                          float(c / (g * g)) + 0.5f);
  }
  const Scene s = make_thesis_points(n, 1);
  ASSERT_EQ(s.spheres.size(), n);
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(s.spheres[i].centre, expected[i]) << "point " << i;
    EXPECT_EQ(s.spheres[i].radius, 0.5f);
  }
  EXPECT_TRUE(s.triangles.empty());
}

TEST(ThesisPoints, DistinctCellsCountAndReproducibility) {
  for (std::uint32_t n : {1u, 2u, 7u, 16u, 1000u, 4096u, 64000u}) {
    SCOPED_TRACE(n);
    const Scene s = make_thesis_points(n, 42);
    ASSERT_EQ(s.spheres.size(), n);
    const float g = static_cast<float>(thesis_grid_size(n));
    std::set<std::tuple<float, float, float>> cells;
    for (const auto& p : s.spheres) {
      EXPECT_TRUE(cells.emplace(p.centre.x, p.centre.y, p.centre.z).second);
      for (int a = 0; a < 3; ++a) {
        EXPECT_EQ(p.centre[a] - std::floor(p.centre[a]), 0.5f);
        EXPECT_GT(p.centre[a], 0.0f);
        EXPECT_LT(p.centre[a], g);
      }
    }
    const Scene again = make_thesis_points(n, 42);
    for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(s.spheres[i].centre, again.spheres[i].centre);
  }
  const Scene a = make_thesis_points(100, 1), b = make_thesis_points(100, 2);
  int same = 0;
  for (int i = 0; i < 100; ++i) same += a.spheres[i].centre == b.spheres[i].centre;
  EXPECT_LT(same, 10);
  EXPECT_EQ(make_thesis_points(100).spheres[5].centre,
            a.spheres[5].centre);  // the default seed is 1
}

TEST(SubdividedSphere, CountsUnitRadiusOutwardAndClosed) {
  for (int sub = 0; sub <= 4; ++sub) {
    SCOPED_TRACE(sub);
    const Scene s = make_subdivided_sphere(sub);
    const std::size_t f = 20u << (2 * sub);
    EXPECT_EQ(s.triangles.size(), f);
    EXPECT_EQ(s.vertices.size(), 10u * (f / 20) + 2u);
    for (const auto& v : s.vertices) EXPECT_NEAR(glm::length(v), 1.0f, 1e-6f);
    std::map<std::pair<std::uint32_t, std::uint32_t>, int> edges;
    for (const auto& t : s.triangles) {
      const glm::vec3 centroid =
          (s.vertices[t.v[0]] + s.vertices[t.v[1]] + s.vertices[t.v[2]]) / 3.0f;
      EXPECT_GT(glm::dot(normal_of(s, t), centroid), 0.0f);
      for (int k = 0; k < 3; ++k) ++edges[{t.v[k], t.v[(k + 1) % 3]}];
    }
    // Closed and consistently wound: every directed edge once, and its reverse once.
    for (const auto& [e, count] : edges) {
      EXPECT_EQ(count, 1);
      EXPECT_EQ(edges.count({e.second, e.first}), 1u);
    }
  }
  EXPECT_THROW(make_subdivided_sphere(-1), Error);
  EXPECT_THROW(make_subdivided_sphere(max_sphere_subdivisions + 1), Error);
}

TEST(SubdividedSphere, ExactRadialNormalsPerVertex) {
  for (int sub : {0, 3}) {
    SCOPED_TRACE(sub);
    const Scene s = make_subdivided_sphere(sub);
    ASSERT_EQ(s.normals.size(), s.vertices.size());
    for (std::size_t i = 0; i < s.vertices.size(); ++i) {
      EXPECT_NEAR(glm::length(s.normals[i]), 1.0f, 1e-7f);
      // On the unit sphere the normal is the position itself.
      EXPECT_NEAR(glm::distance(s.normals[i], s.vertices[i]), 0.0f, 1e-7f) << i;
    }
    for (const auto& t : s.triangles)
      for (int k = 0; k < 3; ++k) EXPECT_EQ(t.n[k], t.v[k]);
    EXPECT_NO_THROW(s.validate());
  }
}

TEST(Box, TwelveOutwardTriangles) {
  const Scene s = make_box({-1, 0, 2}, {3, 1, 5});
  ASSERT_EQ(s.triangles.size(), 12u);
  const Bounds b = s.bounds();
  EXPECT_EQ(b.lo, glm::vec3(-1, 0, 2));
  EXPECT_EQ(b.hi, glm::vec3(3, 1, 5));
  const glm::vec3 centre(1, 0.5f, 3.5f);
  for (const auto& t : s.triangles) {
    const glm::vec3 c = (s.vertices[t.v[0]] + s.vertices[t.v[1]] + s.vertices[t.v[2]]) / 3.0f;
    EXPECT_GT(glm::dot(normal_of(s, t), c - centre), 0.0f);
  }
  EXPECT_THROW(make_box({0, 0, 0}, {1, 0, 1}), Error);
}

TEST(Boxes, BoxesOnAFloor) {
  const Scene s = make_boxes();
  EXPECT_EQ(s.triangles.size(), 4u * 12u);
  expect_distinct_material_names(s);
  EXPECT_FLOAT_EQ(s.bounds().lo.y, -0.1f);
}

TEST(Room, WallsColoursLightAndCamera) {
  const Scene s = make_room();
  EXPECT_EQ(s.triangles.size(), 12u);
  expect_distinct_material_names(s);
  const Bounds b = s.bounds();
  EXPECT_EQ(b.lo, glm::vec3(-1, 0, -1));
  EXPECT_EQ(b.hi, glm::vec3(1, 2, 1));
  ASSERT_EQ(s.lights.size(), 1u);
  EXPECT_GT(s.lights[0].position.y, 1.5f);
  EXPECT_LT(s.lights[0].position.y, 2.0f);
  ASSERT_TRUE(s.camera.has_value());
  const glm::vec3 inside(0, 1, 0);
  for (const auto& t : s.triangles) {
    const glm::vec3 c = (s.vertices[t.v[0]] + s.vertices[t.v[1]] + s.vertices[t.v[2]]) / 3.0f;
    EXPECT_GT(glm::dot(normal_of(s, t), inside - c), 0.0f) << "walls face inwards";
    const Material& m = s.materials[t.material];
    if (c.x < -0.99f) EXPECT_EQ(m.name, "room_red");
    if (c.x > 0.99f) EXPECT_EQ(m.name, "room_green");
  }
  const Material* red = material_named(s, "room_red");
  const Material* green = material_named(s, "room_green");
  ASSERT_TRUE(red && green);
  EXPECT_GT(red->diffuse.r, 3.0f * red->diffuse.g);
  EXPECT_GT(green->diffuse.g, 3.0f * green->diffuse.r);
}

TEST(DefaultScene, HasEveryIngredient) {
  const Scene s = make_default_scene();
  expect_distinct_material_names(s);
  const Material* mirror = material_named(s, "mirror");
  const Material* glass = material_named(s, "glass");
  ASSERT_TRUE(mirror && glass);
  EXPECT_FLOAT_EQ(mirror->reflectivity, 0.9f);
  EXPECT_FLOAT_EQ(glass->transparency, 0.9f);
  EXPECT_FLOAT_EQ(glass->ior, 1.5f);
  EXPECT_GT(s.triangles.size(), 12u + 3u * 12u);
  EXPECT_GT(s.spheres.size(), 20u);
  ASSERT_TRUE(s.camera.has_value());
  EXPECT_GE(s.lights.size(), 1u);
  EXPECT_LE(s.lights.size(), 2u);
  const std::uint32_t f = s.features();
  for (std::uint32_t bit :
       {OCT_FEATURE_TRIANGLES, OCT_FEATURE_SPHERES, OCT_FEATURE_REFLECTION, OCT_FEATURE_REFRACTION})
    EXPECT_NE(f & bit, 0u) << bit;
  // Everything but the fill light sits inside the room.
  const Bounds b = s.bounds();
  EXPECT_GE(b.lo.x, -1.0f);
  EXPECT_LE(b.hi.y, 2.0f);
  for (const auto& sp : s.spheres) EXPECT_LT(glm::length(sp.centre - glm::vec3(0, 1, 0)), 1.8f);
  EXPECT_NO_THROW(s.validate());
}

namespace {

OctRay ray_from(const glm::dvec3& o, const glm::dvec3& d) {
  return OctRay{float4{float(o.x), float(o.y), float(o.z), 0.0f},
                float4{float(d.x), float(d.y), float(d.z), INFINITY}};
}

glm::dvec3 vec_of(const float4& v) { return {v.x, v.y, v.z}; }

// The geometric normal of primitive `id` at `p`, facing against `dir`.
glm::dvec3 facing_normal(const Scene& s, std::int32_t id, const glm::dvec3& p,
                         const glm::dvec3& dir) {
  glm::dvec3 n;
  if (static_cast<std::size_t>(id) < s.triangles.size()) {
    const Triangle& t = s.triangles[id];
    const glm::dvec3 a(s.vertices[t.v[0]]), b(s.vertices[t.v[1]]), c(s.vertices[t.v[2]]);
    n = glm::normalize(glm::cross(b - a, c - a));
  } else {
    n = glm::normalize(p - glm::dvec3(s.spheres[id - s.triangles.size()].centre));
  }
  return glm::dot(n, dir) > 0.0 ? -n : n;
}

const Material& material_of_prim(const Scene& s, std::int32_t id) {
  const std::size_t nt = s.triangles.size();
  return s.materials[static_cast<std::size_t>(id) < nt ? s.triangles[id].material
                                                       : s.spheres[id - nt].material];
}

// Whether point p (on a surface with normal n) sees the light: it faces it and nothing lies on
// the segment between them.
bool sees_light(const ReferenceTracer& ref, const glm::dvec3& p, const glm::dvec3& n,
                const glm::dvec3& light) {
  const glm::dvec3 to = light - p;
  if (glm::dot(to, n) <= 0.0) return false;
  const double dist = glm::length(to);
  const RefHit h = ref.closest(ray_from(p + 1e-4 * n, to / dist));
  return !(h.prim >= 0 && h.t < dist - 2e-4);
}

}  // namespace

TEST(DefaultScene, MirrorReflectsLitPartsOfTheRoom) {
  const Scene s = make_default_scene();
  const ReferenceTracer ref(s);
  const FrameParams frame = make_frame(*s.camera, s.lights, s.background, 96, 96);
  std::size_t on_mirror = 0, reflects_geometry = 0, reflects_lit = 0;
  for (const OctRay& r : camera_rays(frame)) {
    const RefHit h = ref.closest(r);
    if (h.prim < 0 || material_of_prim(s, h.prim).name != "mirror") continue;
    ++on_mirror;
    // t counts in units of the ray's direction, which need not be unit length.
    const glm::dvec3 p = vec_of(r.org_tmin) + h.t * vec_of(r.dir_tmax);
    const glm::dvec3 d = glm::normalize(vec_of(r.dir_tmax));
    const glm::dvec3 n = facing_normal(s, h.prim, p, d);
    const glm::dvec3 refl = d - 2.0 * glm::dot(d, n) * n;
    const RefHit seen = ref.closest(ray_from(p + 1e-4 * n, refl));
    if (seen.prim < 0) continue;
    ++reflects_geometry;
    const glm::dvec3 q = p + 1e-4 * n + seen.t * refl;
    const glm::dvec3 qn = facing_normal(s, seen.prim, q, refl);
    if (sees_light(ref, q, qn, glm::dvec3(s.lights[0].position))) ++reflects_lit;
  }
  // The mirror is a prominent part of the picture, and what it shows is the room, mostly lit,
  // rather than the open front of the room and the black beyond it.
  EXPECT_GT(on_mirror, 96u * 96u / 25u);
  EXPECT_GE(reflects_geometry, on_mirror * 98 / 100) << on_mirror;
  EXPECT_GE(reflects_lit, on_mirror / 2) << reflects_geometry;
}

TEST(DefaultScene, FloorReceivesShadowsFromTheCeilingLight) {
  const Scene s = make_default_scene();
  const ReferenceTracer ref(s);
  const glm::dvec3 light(s.lights[0].position);
  int lit = 0, shadowed = 0;
  for (int i = 0; i < 40; ++i)
    for (int k = 0; k < 40; ++k) {
      const glm::dvec3 p(-0.975 + 0.05 * i, 0.0, -0.975 + 0.05 * k);
      (sees_light(ref, p, {0, 1, 0}, light) ? lit : shadowed) += 1;
    }
  EXPECT_GT(shadowed, 40) << "the blocks and the ball cast shadows on the floor";
  EXPECT_GT(lit, 800);
  EXPECT_NE(s.features() & OCT_FEATURE_SHADOWS, 0u);
}

TEST(DefaultScene, GlassBallIsSmoothAndRefracts) {
  const Scene s = make_default_scene();
  const Material* glass = material_named(s, "glass");
  ASSERT_TRUE(glass);
  EXPECT_GT(glass->transparency, 0.0f);
  EXPECT_FLOAT_EQ(glass->ior, 1.5f);
  std::size_t glass_triangles = 0;
  Bounds ball;
  for (const auto& t : s.triangles)
    if (s.materials[t.material].name == "glass")
      for (auto v : t.v) ball.grow(s.vertices[v]);
  const glm::vec3 centre = 0.5f * (ball.lo + ball.hi);
  for (const auto& t : s.triangles) {
    if (s.materials[t.material].name != "glass") {
      EXPECT_FALSE(t.has_normals()) << "only the ball is smooth";
      continue;
    }
    ++glass_triangles;
    ASSERT_TRUE(t.has_normals());
    for (int k = 0; k < 3; ++k)
      EXPECT_GT(glm::dot(s.normals[t.n[k]], glm::normalize(s.vertices[t.v[k]] - centre)), 0.99999f);
  }
  EXPECT_EQ(glass_triangles, 1280u);
}

TEST(LoadScene, BuiltinSpecs) {
  const Scene d = load_scene("builtin:default");
  EXPECT_EQ(d.source, "builtin:default");
  EXPECT_EQ(d.lights.size(), make_default_scene().lights.size());
  const Scene p = load_scene("builtin:points:500");
  EXPECT_EQ(p.source, "builtin:points:500");
  EXPECT_EQ(p.spheres.size(), 500u);
  EXPECT_EQ(p.spheres[3].centre, make_thesis_points(500, 1).spheres[3].centre);
  EXPECT_TRUE(p.camera.has_value());
  EXPECT_EQ(p.lights.size(), 1u);
  EXPECT_EQ(load_scene("builtin:points:500:9").spheres[3].centre,
            make_thesis_points(500, 9).spheres[3].centre);
  EXPECT_EQ(load_scene("builtin:sphere").triangles.size(), 1280u);
  EXPECT_EQ(load_scene("builtin:sphere:0").triangles.size(), 20u);
  EXPECT_EQ(load_scene("builtin:boxes").triangles.size(), 48u);
  const Scene r = load_scene("builtin:room");
  EXPECT_EQ(r.lights.size(), 1u);
  EXPECT_EQ(r.camera->eye, make_room().camera->eye);
}

TEST(LoadScene, FilesByCaseInsensitiveExtension) {
  const std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float "
      "z\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 "
      "0 1 2\n";
  for (const char* name : {"a.ply", "b.PLY", "c.Ply"}) {
    const std::string path = octrace::test::write_scratch(name, ply).string();
    const Scene s = load_scene(path);
    EXPECT_EQ(s.source, path);
    EXPECT_EQ(s.triangles.size(), 1u);
    ASSERT_TRUE(s.camera.has_value());
    EXPECT_EQ(s.camera->target, default_camera_for(s.bounds()).target);
    ASSERT_EQ(s.lights.size(), 1u);
    EXPECT_EQ(s.lights[0].position, default_light_for(s.bounds()).position);
  }
  const std::string obj =
      octrace::test::write_scratch("d.OBJ", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").string();
  EXPECT_EQ(load_scene(obj).triangles.size(), 1u);
  const std::string json =
      octrace::test::write_scratch("e.Json", R"({"objects": [{"type": "box"}]})").string();
  EXPECT_EQ(load_scene(json).triangles.size(), 12u);
}
