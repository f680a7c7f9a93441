// The host scene model on its own: shading normals (validation, append's transform,
// compute_vertex_normals, the normal modes), the feature rules of Scene::features() and the
// --features names of feature_mask.h.
#include <gtest/gtest.h>

#include <cmath>
#include <glm/gtc/matrix_transform.hpp>
#include <limits>
#include <string>
#include <vector>

#include "octrace/error.h"
#include "octrace/feature_mask.h"
#include "octrace/kernel_types.h"
#include "octrace/scene.h"
#include "octrace/scenes.h"

using namespace octrace;

namespace {

// One triangle in the plane z = 0 with the given normal at every corner.
Scene smooth_triangle(const glm::vec3& normal) {
  Scene s;
  s.source = "tri";
  s.add_material(Material{});
  s.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  s.normals = {normal};
  Triangle t{{0, 1, 2}, 0};
  t.n[0] = t.n[1] = t.n[2] = 0;
  s.triangles.push_back(t);
  return s;
}

std::string validate_error(const Scene& s) {
  try {
    s.validate();
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "validate() accepted the scene";
  return {};
}

void expect_contains(const std::string& msg, const std::string& part) {
  EXPECT_NE(msg.find(part), std::string::npos) << "'" << part << "' not in: " << msg;
}

void expect_near(const glm::vec3& a, const glm::vec3& b, float tol) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

}  // namespace

TEST(SceneNormals, FlatTriangleAggregateStillWorks) {
  const Triangle t{{3, 4, 5}, 7};
  EXPECT_EQ(t.material, 7u);
  EXPECT_FALSE(t.has_normals());
  for (auto n : t.n) EXPECT_EQ(n, kNoNormal);
}

TEST(SceneNormals, ValidateAcceptsGoodNormals) {
  EXPECT_NO_THROW(smooth_triangle({0, 0, 1}).validate());
  // A tiny normal still has a direction.
  EXPECT_NO_THROW(smooth_triangle({0, 0, 1e-30f}).validate());
}

TEST(SceneNormals, ValidateRejectsBadNormals) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  expect_contains(validate_error(smooth_triangle({0, nan, 1})), "tri: normal 0 has a NaN");
  expect_contains(validate_error(smooth_triangle({inf, 0, 1})), "normal 0 has a NaN or infinite");
  expect_contains(validate_error(smooth_triangle({0, 0, 0})), "tri: normal 0 has zero length");
  Scene range = smooth_triangle({0, 0, 1});
  range.triangles[0].n[2] = 1;
  expect_contains(validate_error(range), "triangle 0 uses normal 1 but there are 1 normals");
  Scene mixed = smooth_triangle({0, 0, 1});
  mixed.triangles[0].n[1] = kNoNormal;
  expect_contains(validate_error(mixed), "triangle 0 has normals at 2 of its 3 corners");
}

TEST(SceneNormals, AppendUsesTheInverseTransposeAndOffsetsIndices) {
  const glm::vec3 n = glm::normalize(glm::vec3(1, 1, 0));
  const Scene part = smooth_triangle(n);
  Scene s;
  s.append(make_box({0, 0, 0}, {1, 1, 1}), glm::mat4(1.0f));  // 8 vertices, no normals
  const glm::mat4 xf = glm::translate(glm::mat4(1.0f), glm::vec3(5, 0, 0)) *
                       glm::rotate(glm::mat4(1.0f), glm::radians(90.0f), glm::vec3(0, 0, 1)) *
                       glm::scale(glm::mat4(1.0f), glm::vec3(2, 1, 1));
  s.append(part, xf);
  s.append(part, glm::mat4(1.0f));
  ASSERT_EQ(s.normals.size(), 2u);
  ASSERT_EQ(s.triangles.size(), 14u);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(s.triangles[11].n[k], kNoNormal);
    EXPECT_EQ(s.triangles[12].n[k], 0u);
    EXPECT_EQ(s.triangles[13].n[k], 1u);
  }
  // Scaling x by 2 turns the normal (1, 1, 0) into (1/2, 1, 0) before the rotation maps (x, y)
  // to (-y, x); translation does not touch it.
  const glm::vec3 expected = glm::normalize(glm::vec3(-1.0f, 0.5f, 0.0f));
  expect_near(s.normals[0], expected, 1e-6f);
  EXPECT_NEAR(glm::length(s.normals[0]), 1.0f, 1e-6f);
  // Still perpendicular to the transformed surface direction (1, -1, 0).
  const glm::vec3 tangent = glm::vec3(xf * glm::vec4(1, -1, 0, 0));
  EXPECT_NEAR(glm::dot(s.normals[0], tangent), 0.0f, 1e-6f);
  expect_near(s.normals[1], n, 1e-6f);
  EXPECT_NO_THROW(s.validate());
}

TEST(SceneNormals, AppendThroughASingularTransformDropsNormals) {
  Scene s;
  s.append(smooth_triangle({0, 0, 1}), glm::scale(glm::mat4(1.0f), glm::vec3(1, 1, 0)));
  EXPECT_TRUE(s.normals.empty());
  EXPECT_FALSE(s.triangles[0].has_normals());
  EXPECT_NO_THROW(s.validate());
}

TEST(SceneNormals, ComputedNormalsOfAnIcosphereAreNearlyRadial) {
  Scene s = make_subdivided_sphere(3);
  s.normals.clear();
  for (auto& t : s.triangles) t.n[0] = t.n[1] = t.n[2] = kNoNormal;
  compute_vertex_normals(s);
  ASSERT_EQ(s.normals.size(), s.vertices.size());
  for (const auto& t : s.triangles) {
    ASSERT_TRUE(t.has_normals());
    for (int k = 0; k < 3; ++k) {
      const glm::vec3 n = s.normals[t.n[k]];
      EXPECT_NEAR(glm::length(n), 1.0f, 1e-6f);
      // Within about a degree of the exact normal, the vertex's direction.
      EXPECT_GT(glm::dot(n, glm::normalize(s.vertices[t.v[k]])), 0.9998f);
    }
  }
  EXPECT_NO_THROW(s.validate());
}

TEST(SceneNormals, ComputedNormalsAreAreaWeighted) {
  // A big triangle in z = 0 (area 50, normal +z) and a small one in x = 0 (area 0.5, normal +x)
  // share vertex 0.
  Scene s;
  s.add_material(Material{});
  s.vertices = {{0, 0, 0}, {10, 0, 0}, {0, 10, 0}, {0, 1, 0}, {0, 0, 1}};
  s.triangles = {Triangle{{0, 1, 2}, 0}, Triangle{{0, 3, 4}, 0}};
  compute_vertex_normals(s);
  const glm::vec3 expected = glm::normalize(glm::vec3(1, 0, 100));
  expect_near(s.normals[s.triangles[0].n[0]], expected, 1e-6f);
  EXPECT_EQ(s.triangles[0].n[0], s.triangles[1].n[0]);
  expect_near(s.normals[s.triangles[0].n[1]], {0, 0, 1}, 0.0f);
  expect_near(s.normals[s.triangles[1].n[1]], {1, 0, 0}, 0.0f);
}

TEST(SceneNormals, ComputedNormalsLeaveCancellingVerticesFlat) {
  // The same triangle wound both ways: its face normals cancel exactly at every vertex.
  Scene s;
  s.add_material(Material{});
  s.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {5, 5, 5}};
  s.triangles = {Triangle{{0, 1, 2}, 0}, Triangle{{0, 2, 1}, 0}};
  compute_vertex_normals(s);
  EXPECT_TRUE(s.normals.empty());
  for (const auto& t : s.triangles) EXPECT_FALSE(t.has_normals());
  EXPECT_NO_THROW(s.validate());

  // A tilted square sheet around centre c: the front a fan of 4 triangles, the back (wound the
  // other way) a fan of 8 through the edges' midpoints. At c they cancel but for the rounding of
  // the float midpoints, which must not become a direction; the corners keep real normals.
  Scene sheet;
  sheet.add_material(Material{});
  const glm::vec3 c(0.1f, 0.2f, 0.3f), u(1.0f, 0.3f, 0.2f), v(0.1f, 1.0f, 0.7f);
  sheet.vertices = {c, c + u, c + v, c - u, c - v};
  for (std::uint32_t i = 0; i < 4; ++i)
    sheet.vertices.push_back(0.5f * (sheet.vertices[1 + i] + sheet.vertices[1 + (i + 1) % 4]));
  for (std::uint32_t i = 0; i < 4; ++i) {
    const std::uint32_t r = 1 + i, next = 1 + (i + 1) % 4, mid = 5 + i;
    sheet.triangles.push_back(Triangle{{0, r, next}, 0});
    sheet.triangles.push_back(Triangle{{0, mid, r}, 0});
    sheet.triangles.push_back(Triangle{{0, next, mid}, 0});
  }
  compute_vertex_normals(sheet);
  for (const auto& t : sheet.triangles) EXPECT_FALSE(t.has_normals()) << "they all touch c";
  EXPECT_EQ(sheet.normals.size(), 8u) << "every vertex but c";
  EXPECT_NO_THROW(sheet.validate());
}

TEST(SceneNormals, ModesReplaceOrClearNormals) {
  EXPECT_EQ(parse_normal_mode("file"), NormalMode::File);
  EXPECT_EQ(parse_normal_mode("computed"), NormalMode::Computed);
  EXPECT_EQ(parse_normal_mode("flat"), NormalMode::Flat);
  EXPECT_FALSE(parse_normal_mode("smooth").has_value());
  EXPECT_FALSE(parse_normal_mode("").has_value());
  Scene s = make_subdivided_sphere(1);
  apply_normal_mode(s, NormalMode::Computed);
  EXPECT_EQ(s.normals.size(), s.vertices.size());
  for (const auto& t : s.triangles) EXPECT_TRUE(t.has_normals());
  const auto before = s.normals;
  apply_normal_mode(s, NormalMode::File);
  EXPECT_EQ(s.normals, before);
  apply_normal_mode(s, NormalMode::Flat);
  EXPECT_TRUE(s.normals.empty());
  for (const auto& t : s.triangles) EXPECT_FALSE(t.has_normals());
}

namespace {

Material named(const std::string& name) {
  Material m;
  m.name = name;
  return m;
}

// n triangles (side by side in z = 0) with material `material`, and `lights` lights.
Scene triangles(int n, int lights, std::uint32_t material = 0) {
  Scene s;
  Material plain = named("plain");
  plain.specular = glm::vec3(0.0f);
  s.add_material(plain);
  for (int i = 0; i < n; ++i) {
    const auto base = static_cast<std::uint32_t>(s.vertices.size());
    const float x = 2.0f * static_cast<float>(i);
    s.vertices.insert(s.vertices.end(), {{x, 0, 0}, {x + 1, 0, 0}, {x, 1, 0}});
    s.triangles.push_back(Triangle{{base, base + 1, base + 2}, material});
  }
  for (int i = 0; i < lights; ++i) s.lights.push_back(PointLight{{0, 0, 5}, glm::vec3(1.0f)});
  return s;
}

bool has(std::uint32_t mask, std::uint32_t bit) { return (mask & bit) != 0; }

}  // namespace

TEST(SceneFeatures, PrimitiveKindsPresent) {
  EXPECT_EQ(Scene{}.features(), 0u);
  EXPECT_EQ(triangles(1, 0).features(), OCT_FEATURE_TRIANGLES);
  Scene spheres;
  spheres.add_material(named("plain"));
  spheres.materials[0].specular = glm::vec3(0.0f);
  spheres.spheres.push_back(Sphere{{0, 0, 0}, 1.0f, 0});
  EXPECT_EQ(spheres.features(), OCT_FEATURE_SPHERES);
  Scene both = triangles(1, 0);
  both.spheres.push_back(Sphere{{0, 0, 0}, 1.0f, 0});
  EXPECT_EQ(both.features(), OCT_FEATURE_TRIANGLES | OCT_FEATURE_SPHERES);
}

TEST(SceneFeatures, ShadowsNeedALightAndTwoPrimitives) {
  EXPECT_FALSE(has(triangles(3, 0).features(), OCT_FEATURE_SHADOWS)) << "a mesh without lights";
  EXPECT_FALSE(has(triangles(1, 1).features(), OCT_FEATURE_SHADOWS)) << "a single triangle";
  EXPECT_TRUE(has(triangles(2, 1).features(), OCT_FEATURE_SHADOWS));
  Scene sphere;
  sphere.add_material(named("plain"));
  sphere.spheres.push_back(Sphere{{0, 0, 0}, 1.0f, 0});
  sphere.lights.push_back(PointLight{{0, 5, 0}, glm::vec3(1.0f)});
  EXPECT_FALSE(has(sphere.features(), OCT_FEATURE_SHADOWS)) << "a single sphere";
  sphere.spheres.push_back(Sphere{{0, 3, 0}, 1.0f, 0});
  EXPECT_TRUE(has(sphere.features(), OCT_FEATURE_SHADOWS));
  Scene black = triangles(2, 1);
  black.lights[0].color = glm::vec3(0.0f);
  EXPECT_FALSE(has(black.features(), OCT_FEATURE_SHADOWS)) << "a black light";
  EXPECT_TRUE(has(make_subdivided_sphere(1).features(), OCT_FEATURE_TRIANGLES));
}

TEST(SceneFeatures, ReflectionOnlyFromAUsedMirror) {
  Scene s = triangles(2, 1);
  Material mirror = named("mirror");
  mirror.specular = glm::vec3(0.0f);
  mirror.reflectivity = 0.8f;
  const std::uint32_t m = s.add_material(mirror);
  EXPECT_FALSE(has(s.features(), OCT_FEATURE_REFLECTION)) << "the mirror material is unused";
  s.triangles[1].material = m;
  EXPECT_TRUE(has(s.features(), OCT_FEATURE_REFLECTION));
  s.triangles[1].material = 0;
  s.spheres.push_back(Sphere{{0, 0, 0}, 1.0f, m});
  EXPECT_TRUE(has(s.features(), OCT_FEATURE_REFLECTION)) << "a mirror sphere";
}

TEST(SceneFeatures, RefractionOnlyFromAUsedTransparentMaterial) {
  Scene s = triangles(2, 1);
  Material glass = named("glass");
  glass.specular = glm::vec3(0.0f);
  glass.transparency = 0.5f;
  const std::uint32_t g = s.add_material(glass);
  EXPECT_FALSE(has(s.features(), OCT_FEATURE_REFRACTION)) << "the glass material is unused";
  s.triangles[0].material = g;
  const std::uint32_t f = s.features();
  EXPECT_TRUE(has(f, OCT_FEATURE_REFRACTION));
  EXPECT_FALSE(has(f, OCT_FEATURE_REFLECTION)) << "transparency alone asks for no mirror";
}

TEST(SceneFeatures, SpecularNeedsAUsedHighlightAndALight) {
  Scene s = triangles(2, 1);
  EXPECT_FALSE(has(s.features(), OCT_FEATURE_SPECULAR)) << "specular colour 0";
  Material shiny = named("shiny");
  shiny.specular = glm::vec3(0.0f, 0.1f, 0.0f);
  const std::uint32_t m = s.add_material(shiny);
  EXPECT_FALSE(has(s.features(), OCT_FEATURE_SPECULAR)) << "the shiny material is unused";
  s.triangles[0].material = m;
  EXPECT_TRUE(has(s.features(), OCT_FEATURE_SPECULAR));
  s.lights.clear();
  EXPECT_FALSE(has(s.features(), OCT_FEATURE_SPECULAR)) << "no light, no highlight";
}

TEST(SceneFeatures, EveryBitOfTheDefaultScene) {
  EXPECT_EQ(make_default_scene().features(), OCT_FEATURE_ALL);
}

namespace {

std::string features_error(const std::string& text, std::uint32_t scene_mask) {
  try {
    parse_features(text, scene_mask);
  } catch (const OptionError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind("--features: ", 0), 0u) << msg;
    return msg;
  }
  ADD_FAILURE() << "--features " << text << " was accepted";
  return {};
}

}  // namespace

TEST(SceneFeatureMask, AutoAllAndLists) {
  const std::uint32_t scene = OCT_FEATURE_TRIANGLES | OCT_FEATURE_SHADOWS | OCT_FEATURE_SPECULAR;
  EXPECT_EQ(parse_features("auto", scene), scene);
  EXPECT_EQ(parse_features("all", scene), OCT_FEATURE_ALL);
  EXPECT_EQ(parse_features("triangles", scene), OCT_FEATURE_TRIANGLES);
  EXPECT_EQ(parse_features("shadows,triangles", scene),
            OCT_FEATURE_TRIANGLES | OCT_FEATURE_SHADOWS);
  EXPECT_EQ(parse_features("triangles,spheres,shadows,reflection,refraction,specular", scene),
            OCT_FEATURE_ALL);
  // Effects and kinds the scene does not have may be added; they change nothing.
  EXPECT_EQ(parse_features("triangles,spheres,reflection", scene),
            OCT_FEATURE_TRIANGLES | OCT_FEATURE_SPHERES | OCT_FEATURE_REFLECTION);
}

TEST(SceneFeatureMask, RefusesUnknownNamesAndMissingKinds) {
  const std::uint32_t both = OCT_FEATURE_TRIANGLES | OCT_FEATURE_SPHERES;
  const std::string spheres = features_error("triangles,shadows", both);
  expect_contains(spheres, "spheres");
  expect_contains(features_error("spheres", both), "'triangles'");
  expect_contains(features_error("triangles,shadow", OCT_FEATURE_TRIANGLES),
                  "unknown feature 'shadow'");
  expect_contains(features_error("Triangles", OCT_FEATURE_TRIANGLES), "unknown feature");
  expect_contains(features_error("", OCT_FEATURE_TRIANGLES), "empty feature name");
  expect_contains(features_error("triangles,", OCT_FEATURE_TRIANGLES), "empty feature name");
  expect_contains(features_error("auto,shadows", OCT_FEATURE_TRIANGLES), "stands alone");
}

TEST(SceneFeatureMask, NamesInBitOrderAndRoundTrip) {
  EXPECT_EQ(feature_names(OCT_FEATURE_SHADOWS | OCT_FEATURE_TRIANGLES),
            (std::vector<std::string>{"triangles", "shadows"}));
  EXPECT_EQ(feature_names(OCT_FEATURE_ALL),
            (std::vector<std::string>{"triangles", "spheres", "shadows", "reflection", "refraction",
                                      "specular"}));
  EXPECT_TRUE(feature_names(0).empty());
  for (std::uint32_t mask = 1; mask <= OCT_FEATURE_ALL; ++mask) {
    if (mask & ~OCT_FEATURE_ALL) continue;
    std::string list;
    for (const auto& n : feature_names(mask)) list += (list.empty() ? "" : ",") + n;
    EXPECT_EQ(parse_features(list, mask & (OCT_FEATURE_TRIANGLES | OCT_FEATURE_SPHERES)), mask)
        << list;
  }
}
