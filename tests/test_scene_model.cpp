// The host scene model on its own: shading normals (validation, append's transform,
// compute_vertex_normals, the normal modes).
#include <gtest/gtest.h>

#include <cmath>
#include <glm/gtc/matrix_transform.hpp>
#include <limits>
#include <string>
#include <vector>

#include "octrace/error.h"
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
