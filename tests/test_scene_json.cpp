// The JSON scene format of docs/scene-format.md: the documented example, transforms, materials,
// every object type, lights and camera, and the errors for bad files.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "octrace/error.h"
#include "octrace/scenes.h"
#include "test_support.h"

using namespace octrace;
using octrace::test::write_scratch;

namespace {

const std::string kTrianglePly =
    "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float "
    "z\n"
    "element face 1\nproperty list uchar int vertex_indices\nend_header\n1 0 0\n0 1 0\n0 0 1\n3 0 "
    "1 2\n";
const std::string kCloudPly =
    "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float "
    "z\n"
    "end_header\n0 0 0\n1 0 0\n";

void expect_vec_near(const glm::vec3& a, const glm::vec3& b, float tol = 1e-5f) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

std::string error_of(const std::string& name, const std::string& json) {
  const std::string path = write_scratch(name, json).string();
  try {
    load_json_scene(path);
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind(path + ":", 0), 0u) << "message does not start with the file: " << msg;
    return msg;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected InputError, got: " << e.what();
    return {};
  }
  ADD_FAILURE() << "expected InputError for " << json;
  return {};
}

void expect_contains(const std::string& msg, const std::string& part) {
  EXPECT_NE(msg.find(part), std::string::npos) << "'" << part << "' not in: " << msg;
}

}  // namespace

TEST(JsonScene, DocumentedExampleLoads) {
  std::ifstream doc(std::string(OCTRACE_SOURCE_DIR) + "/docs/scene-format.md");
  ASSERT_TRUE(doc) << "docs/scene-format.md not found";
  std::stringstream ss;
  ss << doc.rdbuf();
  const std::string text = ss.str();
  const std::size_t begin = text.find("```json\n");
  ASSERT_NE(begin, std::string::npos);
  const std::size_t end = text.find("```", begin + 8);
  write_scratch("bunny.ply", kTrianglePly);
  write_scratch("statue.ply", kCloudPly);
  const std::string path =
      write_scratch("example.json", text.substr(begin + 8, end - begin - 8)).string();
  const Scene s = load_scene(path);
  EXPECT_EQ(s.source, path);
  ASSERT_TRUE(s.camera.has_value());
  EXPECT_EQ(s.camera->fov_deg, 40.0f);
  EXPECT_EQ(s.lights.size(), 2u);
  EXPECT_EQ(s.lights[1].color, glm::vec3(0.35f));
  EXPECT_EQ(s.background, glm::vec3(0.02f, 0.02f, 0.03f));
  // room 12 + bunny 1 + icosphere(3) 1280 + box 12 triangles; statue 2 + thesis 200 spheres.
  EXPECT_EQ(s.triangles.size(), 12u + 1u + 1280u + 12u);
  EXPECT_EQ(s.spheres.size(), 202u);
  EXPECT_EQ(s.spheres[0].radius, 0.01f);
  for (std::size_t i = 0; i < s.materials.size(); ++i)
    for (std::size_t j = i + 1; j < s.materials.size(); ++j)
      EXPECT_NE(s.materials[i].name, s.materials[j].name);
}

TEST(JsonScene, TransformIsScaleThenRotateThenTranslate) {
  write_scratch("tri.ply", kTrianglePly);
  const std::string path = write_scratch("xf.json", R"({
    "objects": [
      { "type": "mesh", "file": "tri.ply",
        "transform": { "scale": 2, "rotate": { "axis": [0, 0, 3], "angle": 90 }, "translate": [1, 0, 0] } },
      { "type": "mesh", "file": "./tri.ply", "transform": { "scale": [1, 2, 3] } }
    ] })")
                               .string();
  const Scene s = load_json_scene(path);
  ASSERT_EQ(s.vertices.size(), 6u);
  expect_vec_near(s.vertices[0], {1, 2, 0});   // (1,0,0) -> (2,0,0) -> (0,2,0) -> (1,2,0)
  expect_vec_near(s.vertices[1], {-1, 0, 0});  // (0,1,0) -> (0,2,0) -> (-2,0,0) -> (-1,0,0)
  expect_vec_near(s.vertices[2], {1, 0, 2});
  expect_vec_near(s.vertices[4], {0, 2, 0});
  expect_vec_near(s.vertices[5], {0, 0, 3});
  EXPECT_EQ(s.triangles[1].v[0], 3u);
  // No camera and no lights in the file: load_json_scene leaves them out, load_scene derives them.
  EXPECT_FALSE(s.camera.has_value());
  EXPECT_TRUE(s.lights.empty());
  const Scene framed = load_scene(path);
  EXPECT_TRUE(framed.camera.has_value());
  EXPECT_EQ(framed.lights.size(), 1u);
}

TEST(JsonScene, MaterialsOverrideAndTable) {
  const std::string path = write_scratch("mat.json", R"({
    "materials": {
      "mirror": { "reflectivity": 0.9, "diffuse": 0.1, "specular": [1, 1, 1], "shininess": 200 },
      "glass": { "transparency": 0.9, "ior": 1.5, "ambient": [0, 0, 0.1] },
      "room_red": { "diffuse": [0.1, 0.2, 0.8] }
    },
    "objects": [
      { "type": "box", "min": [0, 0, 0], "max": [1, 2, 3], "material": "mirror" },
      { "type": "sphere", "subdivisions": 0, "material": "glass" },
      { "type": "room" }
    ] })")
                               .string();
  const Scene s = load_json_scene(path);
  ASSERT_EQ(s.triangles.size(), 12u + 20u + 12u);
  const Material& mirror = s.materials[s.triangles[0].material];
  EXPECT_EQ(mirror.name, "mirror");
  EXPECT_EQ(mirror.reflectivity, 0.9f);
  EXPECT_EQ(mirror.diffuse, glm::vec3(0.1f));
  EXPECT_EQ(mirror.shininess, 200.0f);
  EXPECT_EQ(mirror.ambient, Material{}.ambient);
  const Material& glass = s.materials[s.triangles[12].material];
  EXPECT_EQ(glass.name, "glass");
  EXPECT_EQ(glass.transparency, 0.9f);
  EXPECT_EQ(glass.ambient, glm::vec3(0, 0, 0.1f));
  // The table's room_red replaces the room's own definition.
  bool found = false;
  for (std::size_t t = 32; t < s.triangles.size(); ++t) {
    const Material& m = s.materials[s.triangles[t].material];
    if (m.name == "room_red") {
      found = true;
      EXPECT_EQ(m.diffuse, glm::vec3(0.1f, 0.2f, 0.8f));
    }
  }
  EXPECT_TRUE(found);
  // The room brings its light; with no "lights" array it is kept.
  EXPECT_EQ(s.lights.size(), 1u);
}

TEST(JsonScene, PointCloudsFromFilesAndGenerator) {
  write_scratch("cloud.ply", kCloudPly);
  write_scratch("tri.ply", kTrianglePly);
  const std::string path = write_scratch("pts.json", R"({
    "objects": [
      { "type": "points", "file": "cloud.ply", "radius": 0.25, "transform": { "translate": [0, 0, 5] } },
      { "type": "points", "file": "tri.ply", "radius": 0.1, "transform": { "scale": [1, 3, 2] } },
      { "type": "thesis_points", "count": 10, "seed": 3, "transform": { "scale": 0.5 } }
    ],
    "lights": [] })")
                               .string();
  const Scene s = load_json_scene(path);
  ASSERT_EQ(s.spheres.size(), 2u + 3u + 10u);
  EXPECT_TRUE(s.triangles.empty());
  EXPECT_EQ(s.spheres[1].centre, glm::vec3(1, 0, 5));
  EXPECT_EQ(s.spheres[1].radius, 0.25f);
  expect_vec_near(s.spheres[3].centre, {0, 3, 0});
  EXPECT_FLOAT_EQ(s.spheres[3].radius, 0.3f);  // the largest axis scale
  const Scene direct = make_thesis_points(10, 3);
  for (int i = 0; i < 10; ++i) {
    expect_vec_near(s.spheres[5 + i].centre, direct.spheres[i].centre * 0.5f);
    EXPECT_FLOAT_EQ(s.spheres[5 + i].radius, 0.25f);
  }
  EXPECT_TRUE(s.lights.empty());
}

TEST(JsonScene, NormalsPerObject) {
  // One triangle whose vertices carry the normal (1, 1, 0).
  write_scratch("smooth.ply",
                "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                "property float z\nproperty float nx\nproperty float ny\nproperty float nz\n"
                "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
                "0 0 0 1 1 0\n1 0 0 1 1 0\n0 1 0 1 1 0\n3 0 1 2\n");
  write_scratch("tri.ply", kTrianglePly);
  const std::string path = write_scratch("normals.json", R"({
    "objects": [
      { "type": "mesh", "file": "smooth.ply", "transform": { "scale": [2, 1, 1] } },
      { "type": "mesh", "file": "smooth.ply", "normals": "flat" },
      { "type": "mesh", "file": "tri.ply", "normals": "computed" },
      { "type": "sphere", "subdivisions": 0 },
      { "type": "sphere", "subdivisions": 0, "normals": "flat" },
      { "type": "box", "normals": "computed" },
      { "type": "room", "normals": "file" }
    ] })")
                               .string();
  const Scene s = load_json_scene(path);
  ASSERT_EQ(s.triangles.size(), 1u + 1u + 1u + 20u + 20u + 12u + 12u);
  // The file's normals, through the inverse transpose of the scale.
  ASSERT_TRUE(s.triangles[0].has_normals());
  expect_vec_near(s.normals[s.triangles[0].n[0]], glm::normalize(glm::vec3(0.5f, 1.0f, 0.0f)));
  EXPECT_FALSE(s.triangles[1].has_normals());
  // Computed for a file without normals: the triangle's own normal, (1, 1, 1) normalised.
  ASSERT_TRUE(s.triangles[2].has_normals());
  expect_vec_near(s.normals[s.triangles[2].n[1]], glm::normalize(glm::vec3(1.0f)));
  for (std::size_t t = 3; t < 23; ++t) EXPECT_TRUE(s.triangles[t].has_normals()) << t;
  for (std::size_t t = 23; t < 43; ++t) EXPECT_FALSE(s.triangles[t].has_normals()) << t;
  for (std::size_t t = 43; t < 55; ++t) EXPECT_TRUE(s.triangles[t].has_normals()) << t;
  for (std::size_t t = 55; t < 67; ++t) EXPECT_FALSE(s.triangles[t].has_normals()) << t;
  // One per vertex: 3 from the file, 3 computed, 12 of the sphere, 8 of the box.
  EXPECT_EQ(s.normals.size(), 3u + 3u + 12u + 8u);
}

TEST(JsonScene, CameraLightsBackground) {
  const std::string path = write_scratch("cam.json", R"({
    "objects": [ { "type": "boxes" } ],
    "lights": [ { "position": [1, 2, 3] }, { "position": [0, 5, 0], "color": [0.5, 0.25, 1] } ],
    "background": 0.5,
    "camera": { "eye": [0, 1, 5], "target": [0, 1, 0] } })")
                               .string();
  const Scene s = load_scene(path);
  ASSERT_EQ(s.lights.size(), 2u);
  EXPECT_EQ(s.lights[0].color, glm::vec3(1.0f));
  EXPECT_EQ(s.lights[1].color, glm::vec3(0.5f, 0.25f, 1.0f));
  EXPECT_EQ(s.background, glm::vec3(0.5f));
  ASSERT_TRUE(s.camera.has_value());
  EXPECT_EQ(s.camera->eye, glm::vec3(0, 1, 5));
  EXPECT_EQ(s.camera->up, glm::vec3(0, 1, 0));
  EXPECT_EQ(s.camera->fov_deg, 45.0f);
}

TEST(JsonSceneErrors, ParseErrorNamesTheLine) {
  const std::string msg =
      error_of("syntax.json", "{\n  \"objects\": [\n    { \"type\": \"room\" },\n  ]\n}\n");
  const std::string path = (octrace::test::scratch_dir() / "syntax.json").string();
  EXPECT_EQ(msg.rfind(path + ":4: ", 0), 0u) << msg;
  expect_contains(msg, "byte");
  const std::string truncated = error_of("cut.json", "{\n\"objects\": [ { \"type\": \"room\" }");
  const std::string cut = (octrace::test::scratch_dir() / "cut.json").string();
  EXPECT_EQ(truncated.rfind(cut + ":2: ", 0), 0u) << truncated;
}

TEST(JsonSceneErrors, UnknownKeysAreNamed) {
  expect_contains(error_of("k1.json", R"({ "objects": [ { "type": "room" } ], "lihgts": [] })"),
                  "\"lihgts\"");
  expect_contains(
      error_of("k2.json", R"({ "objects": [ { "type": "room", "transform": { "scael": 2 } } ] })"),
      "\"scael\"");
  expect_contains(
      error_of("k3.json",
               R"({ "materials": { "m": { "difuse": 1 } }, "objects": [ { "type": "room" } ] })"),
      "\"difuse\"");
  expect_contains(error_of("k4.json", R"({ "objects": [ { "type": "box", "size": 2 } ] })"),
                  "\"size\"");
  expect_contains(
      error_of(
          "k5.json",
          R"({ "objects": [ { "type": "room" } ], "camera": { "eye": [0,0,1], "target": [0,0,0], "fovy": 3 } })"),
      "\"fovy\"");
  expect_contains(
      error_of(
          "k6.json",
          R"({ "objects": [ { "type": "room", "transform": { "rotate": { "axis": [0,1,0], "angle": 5, "deg": 1 } } } ] })"),
      "\"deg\"");
}

TEST(JsonSceneErrors, BadNormalsMode) {
  expect_contains(
      error_of("n1.json", R"({ "objects": [ { "type": "sphere", "normals": "smooth" } ] })"),
      "objects[0] (sphere).normals: must be \"file\", \"computed\" or \"flat\"");
  expect_contains(error_of("n2.json", R"({ "objects": [ { "type": "box", "normals": true } ] })"),
                  "objects[0] (box).normals");
  // Spheres need no normals, so point objects do not take the key.
  expect_contains(
      error_of("n3.json",
               R"({ "objects": [ { "type": "thesis_points", "count": 3, "normals": "flat" } ] })"),
      "unknown key \"normals\"");
}

TEST(JsonSceneErrors, BadValues) {
  expect_contains(error_of("v1.json", R"({ "objects": [ { "type": "teapot" } ] })"),
                  "unknown object type");
  expect_contains(
      error_of("v2.json", R"({ "objects": [ { "type": "room", "material": "nope" } ] })"),
      "\"nope\"");
  expect_contains(error_of("v3.json", R"({ "objects": [ ] })"), "objects");
  expect_contains(
      error_of("v4.json", R"({ "objects": [ { "type": "sphere", "subdivisions": 12 } ] })"),
      "subdivisions");
  expect_contains(
      error_of("v5.json", R"({ "objects": [ { "type": "thesis_points", "count": 0 } ] })"),
      "count");
  expect_contains(
      error_of("v6.json",
               R"({ "objects": [ { "type": "room", "transform": { "scale": [1, 0, 1] } } ] })"),
      "scale");
  expect_contains(
      error_of(
          "v7.json",
          R"({ "objects": [ { "type": "room" } ], "camera": { "eye": [0,0,0], "target": [0,0,0] } })"),
      "camera");
  expect_contains(
      error_of(
          "v8.json",
          R"({ "objects": [ { "type": "room", "transform": { "translate": [1, "a", 0] } } ] })"),
      "translate[1]");
  expect_contains(
      error_of(
          "v9.json",
          R"({ "materials": { "m": { "reflectivity": 2 } }, "objects": [ { "type": "room" } ] })"),
      "reflectivity");
  expect_contains(error_of("v10.json", R"([1, 2, 3])"), "must be an object");
  expect_contains(
      error_of("v11.json",
               R"({ "objects": [ { "type": "box", "min": [1, 1, 1], "max": [0, 2, 2] } ] })"),
      "min");
}

TEST(JsonSceneErrors, ReferencedFileProblemsNameBothFiles) {
  const std::string missing =
      error_of("m1.json", R"({ "objects": [ { "type": "mesh", "file": "absent.obj" } ] })");
  expect_contains(missing, "absent.obj");
  expect_contains(missing, "objects[0]");
  write_scratch("broken.ply", kTrianglePly.substr(0, kTrianglePly.size() - 4) + "9\n");
  const std::string broken =
      error_of("m2.json", R"({ "objects": [ { "type": "mesh", "file": "broken.ply" } ] })");
  expect_contains(broken, "broken.ply:13:");
  expect_contains(
      error_of("m3.json", R"({ "objects": [ { "type": "mesh", "file": "scene.txt" } ] })"),
      ".obj or .ply");
  write_scratch("cloud.ply", kCloudPly);
  expect_contains(
      error_of("m4.json", R"({ "objects": [ { "type": "mesh", "file": "cloud.ply" } ] })"),
      "no triangles");
}
