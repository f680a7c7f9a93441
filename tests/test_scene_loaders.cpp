// Loaders on the real models of ../shared/models and on small fixtures written here: PLY in all
// three encodings with every list type, extra properties, triangle strips, unknown elements and
// point clouds; OBJ with quads, negative indices, groups and materials.
#include <gtest/gtest.h>

#include <array>
#include <bit>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "octrace/scenes.h"
#include "test_support.h"

using namespace octrace;
using octrace::test::write_scratch;

namespace {

// A PLY property for the fixture writer: a scalar or a list with its count type.
struct Prop {
  std::string type;
  std::string name;
  std::string count_type;  // empty for a scalar
};

// An element with one row per instance; each row has one value vector per property (one entry
// for a scalar, the items for a list).
struct Elem {
  std::string name;
  std::vector<Prop> props;
  std::vector<std::vector<std::vector<double>>> rows;
};

void put_binary(std::string& out, const std::string& type, double v, bool big_endian) {
  unsigned char b[8];
  std::size_t n = 0;
  auto store = [&](auto x) {
    n = sizeof(x);
    std::memcpy(b, &x, n);
  };
  if (type == "char" || type == "int8")
    store(static_cast<std::int8_t>(v));
  else if (type == "uchar" || type == "uint8")
    store(static_cast<std::uint8_t>(v));
  else if (type == "short" || type == "int16")
    store(static_cast<std::int16_t>(v));
  else if (type == "ushort" || type == "uint16")
    store(static_cast<std::uint16_t>(v));
  else if (type == "int" || type == "int32")
    store(static_cast<std::int32_t>(v));
  else if (type == "uint" || type == "uint32")
    store(static_cast<std::uint32_t>(v));
  else if (type == "float" || type == "float32")
    store(static_cast<float>(v));
  else if (type == "double" || type == "float64")
    store(v);
  else
    ADD_FAILURE() << "fixture writer: unknown type " << type;
  if (big_endian == (std::endian::native == std::endian::little))
    for (std::size_t i = 0; i < n / 2; ++i) std::swap(b[i], b[n - 1 - i]);
  out.append(reinterpret_cast<const char*>(b), n);
}

void put_ascii(std::string& out, const std::string& type, double v) {
  char buf[64];
  const bool is_float =
      type == "float" || type == "float32" || type == "double" || type == "float64";
  if (is_float)
    std::snprintf(buf, sizeof buf, "%.9g", v);
  else
    std::snprintf(buf, sizeof buf, "%lld", static_cast<long long>(v));
  out += buf;
  out += ' ';
}

// format: "ascii", "binary_little_endian" or "binary_big_endian".
std::string make_ply(const std::string& format, const std::vector<Elem>& elems) {
  std::string out = "ply\nformat " + format + " 1.0\ncomment written by test_scene_loaders\n";
  for (const auto& e : elems) {
    out += "element " + e.name + " " + std::to_string(e.rows.size()) + "\n";
    for (const auto& p : e.props)
      out += p.count_type.empty()
                 ? "property " + p.type + " " + p.name + "\n"
                 : "property list " + p.count_type + " " + p.type + " " + p.name + "\n";
  }
  out += "end_header\n";
  const bool ascii = format == "ascii";
  const bool be = format == "binary_big_endian";
  for (const auto& e : elems) {
    for (const auto& row : e.rows) {
      for (std::size_t i = 0; i < e.props.size(); ++i) {
        const Prop& p = e.props[i];
        if (!p.count_type.empty()) {
          if (ascii)
            put_ascii(out, p.count_type, static_cast<double>(row[i].size()));
          else
            put_binary(out, p.count_type, static_cast<double>(row[i].size()), be);
        }
        for (double v : row[i]) {
          if (ascii)
            put_ascii(out, p.type, v);
          else
            put_binary(out, p.type, v, be);
        }
      }
      if (ascii) out += "\n";
    }
  }
  return out;
}

const char* const kFormats[] = {"ascii", "binary_little_endian", "binary_big_endian"};

// Five vertices with extra properties, a triangle, a quad and a pentagon with an extra face
// property, and unknown elements before and after the faces (one with a list, so that skipping
// it depends on reading its counts).
std::vector<Elem> mesh_fixture(const std::string& count_type = "uchar",
                               const std::string& index_type = "int") {
  Elem vertex{"vertex",
              {{"float", "x", ""},
               {"float", "y", ""},
               {"float", "z", ""},
               {"float", "confidence", ""},
               {"uchar", "red", ""},
               {"double", "weights", "uchar"}},
              {}};
  const double xyz[5][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0.5}, {-0.5, 0.5, 0.25}};
  for (int i = 0; i < 5; ++i)
    vertex.rows.push_back({{xyz[i][0]}, {xyz[i][1]}, {xyz[i][2]}, {0.75}, {200}, {1.5, 2.5}});
  Elem edge{"edge",
            {{"int", "vertex1", ""}, {"int", "vertex2", ""}, {"int", "path", "uchar"}},
            {{{0}, {1}, {7, 8, 9}}, {{1}, {2}, {}}}};
  Elem face{"face",
            {{index_type, "vertex_indices", count_type}, {"int", "flags", ""}},
            {{{0, 1, 2}, {7}}, {{0, 1, 2, 3}, {8}}, {{0, 1, 2, 3, 4}, {9}}}};
  Elem tail{"material", {{"float", "ambient", ""}}, {{{0.5}}, {{0.25}}}};
  return {vertex, edge, face, tail};
}

void expect_same_geometry(const Scene& a, const Scene& b) {
  ASSERT_EQ(a.vertices.size(), b.vertices.size());
  for (std::size_t i = 0; i < a.vertices.size(); ++i)
    EXPECT_EQ(a.vertices[i], b.vertices[i]) << "vertex " << i;
  ASSERT_EQ(a.triangles.size(), b.triangles.size());
  for (std::size_t i = 0; i < a.triangles.size(); ++i)
    for (int k = 0; k < 3; ++k)
      EXPECT_EQ(a.triangles[i].v[k], b.triangles[i].v[k]) << "triangle " << i;
  ASSERT_EQ(a.spheres.size(), b.spheres.size());
  for (std::size_t i = 0; i < a.spheres.size(); ++i) {
    EXPECT_EQ(a.spheres[i].centre, b.spheres[i].centre);
    EXPECT_EQ(a.spheres[i].radius, b.spheres[i].radius);
  }
}

std::vector<std::array<std::uint32_t, 3>> triangle_list(const Scene& s) {
  std::vector<std::array<std::uint32_t, 3>> out;
  for (const auto& t : s.triangles) out.push_back({t.v[0], t.v[1], t.v[2]});
  return out;
}

void expect_bounds_near(const Bounds& b, glm::vec3 lo, glm::vec3 hi, float tol) {
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(b.lo[a], lo[a], tol) << "lo axis " << a;
    EXPECT_NEAR(b.hi[a], hi[a], tol) << "hi axis " << a;
  }
}

double seconds_to_load(const std::string& path, Scene& out) {
  const auto t0 = std::chrono::steady_clock::now();
  out = load_ply(path);
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

TEST(PlyLoader, AsciiAndBothBinaryEncodingsGiveTheSameScene) {
  const Scene ascii =
      load_ply(write_scratch("m_ascii.ply", make_ply("ascii", mesh_fixture())).string());
  const std::vector<std::array<std::uint32_t, 3>> expected = {{0, 1, 2}, {0, 1, 2}, {0, 2, 3},
                                                              {0, 1, 2}, {0, 2, 3}, {0, 3, 4}};
  EXPECT_EQ(triangle_list(ascii), expected);
  ASSERT_EQ(ascii.vertices.size(), 5u);
  EXPECT_EQ(ascii.vertices[4], glm::vec3(-0.5f, 0.5f, 0.25f));
  EXPECT_TRUE(ascii.spheres.empty());
  ASSERT_EQ(ascii.materials.size(), 1u);
  for (const char* f : {"binary_little_endian", "binary_big_endian"}) {
    SCOPED_TRACE(f);
    const Scene bin = load_ply(
        write_scratch(std::string("m_") + f + ".ply", make_ply(f, mesh_fixture())).string());
    expect_same_geometry(ascii, bin);
  }
}

TEST(PlyLoader, EveryListCountAndIndexType) {
  const Scene reference =
      load_ply(write_scratch("ref.ply", make_ply("ascii", mesh_fixture())).string());
  const char* count_types[] = {"uchar", "char",  "ushort", "short", "uint",
                               "int",   "uint8", "int32",  "float", "double"};
  const char* index_types[] = {"int",   "uint", "short",  "ushort", "char",
                               "uchar", "int8", "uint16", "int32",  "uint32"};
  int n = 0;
  for (const char* ct : count_types) {
    for (const char* it : index_types) {
      for (const char* f : kFormats) {
        SCOPED_TRACE(std::string(ct) + " " + it + " " + f);
        const auto path =
            write_scratch("t" + std::to_string(n++) + ".ply", make_ply(f, mesh_fixture(ct, it)));
        expect_same_geometry(reference, load_ply(path.string()));
      }
    }
  }
}

TEST(PlyLoader, HeaderWithCrlfAndVertexIndexName) {
  std::string text =
      "ply\r\nformat ascii 1.0\r\nelement vertex 3\r\nproperty double x\r\nproperty double y\r\n"
      "property double z\r\nelement face 1\r\nproperty list uchar uint "
      "vertex_index\r\nend_header\r\n"
      "0 0 0\r\n1 0 0\r\n0 +1 0\r\n3 2 1 0\r\n";
  const Scene s = load_ply(write_scratch("crlf.ply", text).string());
  ASSERT_EQ(s.triangles.size(), 1u);
  EXPECT_EQ(triangle_list(s)[0], (std::array<std::uint32_t, 3>{2, 1, 0}));
  EXPECT_EQ(s.vertices[2], glm::vec3(0, 1, 0));
}

TEST(PlyLoader, TriangleStripsWithRestartsAlternateWinding) {
  Elem vertex{"vertex", {{"float", "x", ""}, {"float", "y", ""}, {"float", "z", ""}}, {}};
  for (int i = 0; i < 6; ++i) vertex.rows.push_back({{double(i)}, {double(i % 2)}, {0}});
  // Strip 0 1 2 3, restart, strip 2 3 4 5 with a repeated vertex (a stitch) in the middle.
  Elem strips{"tristrips", {{"int", "vertex_indices", "int"}}, {{{0, 1, 2, 3, -1, 2, 3, 3, 4, 5}}}};
  const std::vector<std::array<std::uint32_t, 3>> expected = {{0, 1, 2}, {2, 1, 3}, {3, 4, 5}};
  for (const char* f : kFormats) {
    SCOPED_TRACE(f);
    const Scene s = load_ply(
        write_scratch(std::string("strip_") + f + ".ply", make_ply(f, {vertex, strips})).string());
    EXPECT_EQ(triangle_list(s), expected);
  }
}

TEST(PlyLoader, FacesThenStripsKeepFileOrder) {
  Elem vertex{"vertex", {{"float", "x", ""}, {"float", "y", ""}, {"float", "z", ""}}, {}};
  for (int i = 0; i < 5; ++i) vertex.rows.push_back({{double(i)}, {double(i * i)}, {1}});
  Elem face{"face", {{"int", "vertex_indices", "uchar"}}, {{{4, 3, 2}}}};
  Elem strips{"tristrips", {{"int", "vertex_indices", "int"}}, {{{0, 1, 2, 3}}}};
  const Scene s = load_ply(
      write_scratch("fs.ply", make_ply("binary_little_endian", {vertex, face, strips})).string());
  const std::vector<std::array<std::uint32_t, 3>> expected = {{4, 3, 2}, {0, 1, 2}, {2, 1, 3}};
  EXPECT_EQ(triangle_list(s), expected);
}

TEST(PlyLoader, VerticesWithoutFacesArePointCloud) {
  Elem vertex{"vertex",
              {{"float", "x", ""}, {"float", "y", ""}, {"float", "z", ""}, {"uchar", "red", ""}},
              {}};
  vertex.rows = {{{0}, {0}, {0}, {1}}, {{3}, {0}, {0}, {2}}, {{3}, {4}, {0}, {3}}};  // diagonal 5
  for (const char* f : kFormats) {
    SCOPED_TRACE(f);
    const auto path = write_scratch(std::string("pc_") + f + ".ply", make_ply(f, {vertex}));
    const Scene s = load_ply(path.string());
    EXPECT_TRUE(s.triangles.empty());
    ASSERT_EQ(s.spheres.size(), 3u);
    EXPECT_EQ(s.spheres[2].centre, glm::vec3(3, 4, 0));
    EXPECT_FLOAT_EQ(s.spheres[0].radius, 0.025f);
    const Scene r = load_ply(path.string(), PlyOptions{0.125f});
    EXPECT_EQ(r.spheres[1].radius, 0.125f);
  }
  // A face element with no instances is a point cloud too.
  Elem no_faces{"face", {{"int", "vertex_indices", "uchar"}}, {}};
  const Scene s =
      load_ply(write_scratch("pc_empty_faces.ply", make_ply("ascii", {vertex, no_faces})).string());
  EXPECT_EQ(s.spheres.size(), 3u);
  EXPECT_TRUE(s.triangles.empty());
}

TEST(PlyLoader, VertexNormalsInEveryEncodingAndFloatType) {
  const double xyz[4][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  const double nxyz[4][3] = {{0, 0, 1}, {0, 0, 2}, {0.6, 0, 0.8}, {0, 1e-30, 0}};
  const glm::vec3 unit[4] = {{0, 0, 1}, {0, 0, 1}, {0.6f, 0, 0.8f}, {0, 1, 0}};
  for (const char* type : {"float", "double"}) {
    // The normal properties come before the position and between other properties, to show that
    // they are found by name.
    Elem vertex{"vertex",
                {{type, "nx", ""},
                 {"float", "x", ""},
                 {"float", "y", ""},
                 {"uchar", "red", ""},
                 {type, "ny", ""},
                 {"float", "z", ""},
                 {type, "nz", ""}},
                {}};
    for (int i = 0; i < 4; ++i)
      vertex.rows.push_back(
          {{nxyz[i][0]}, {xyz[i][0]}, {xyz[i][1]}, {7}, {nxyz[i][1]}, {xyz[i][2]}, {nxyz[i][2]}});
    Elem face{"face", {{"int", "vertex_indices", "uchar"}}, {{{0, 1, 2, 3}}}};
    for (const char* f : kFormats) {
      SCOPED_TRACE(std::string(type) + " " + f);
      const Scene s =
          load_ply(write_scratch(std::string("n_") + type + f + ".ply", make_ply(f, {vertex, face}))
                       .string());
      ASSERT_EQ(s.normals.size(), 4u);
      for (int i = 0; i < 4; ++i) {
        EXPECT_NEAR(s.normals[i].x, unit[i].x, 1e-6f) << i;
        EXPECT_NEAR(s.normals[i].y, unit[i].y, 1e-6f) << i;
        EXPECT_NEAR(s.normals[i].z, unit[i].z, 1e-6f) << i;
      }
      ASSERT_EQ(s.triangles.size(), 2u);
      for (const auto& t : s.triangles)
        for (int k = 0; k < 3; ++k) EXPECT_EQ(t.n[k], t.v[k]);
      EXPECT_EQ(s.vertices[2], glm::vec3(1, 1, 0));
    }
    // A cloud's spheres need no vertex normals.
    const Scene cloud = load_ply(
        write_scratch(std::string("nc_") + type + ".ply", make_ply("ascii", {vertex})).string());
    EXPECT_EQ(cloud.spheres.size(), 4u);
    EXPECT_TRUE(cloud.normals.empty());
  }
}

TEST(PlyLoader, SinglePointGetsAUsableRadius) {
  Elem vertex{
      "vertex", {{"float", "x", ""}, {"float", "y", ""}, {"float", "z", ""}}, {{{1}, {2}, {3}}}};
  const Scene s = load_ply(write_scratch("one.ply", make_ply("ascii", {vertex})).string());
  ASSERT_EQ(s.spheres.size(), 1u);
  EXPECT_GT(s.spheres[0].radius, 0.0f);
}

TEST(PlyLoader, BunnyRes4) {
  OCT_MODEL_OR_SKIP(path, "bun_zipper_res4.ply");
  const Scene s = load_ply(path.string());
  EXPECT_EQ(s.vertices.size(), 453u);
  EXPECT_EQ(s.triangles.size(), 948u);
  EXPECT_TRUE(s.spheres.empty());
  const Bounds b = s.bounds();
  EXPECT_NEAR(b.hi.x - b.lo.x, 0.16f, 0.01f);
}

TEST(PlyLoader, BunnyFullResolution) {
  OCT_MODEL_OR_SKIP(path, "bun_zipper.ply");
  Scene s;
  const double t = seconds_to_load(path.string(), s);
  RecordProperty("load_seconds", std::to_string(t));
  std::printf("bun_zipper.ply loaded in %.3f s\n", t);
  EXPECT_EQ(s.vertices.size(), 35947u);
  EXPECT_EQ(s.triangles.size(), 69451u);
  const Bounds b = s.bounds();
  EXPECT_NEAR(b.hi.x - b.lo.x, 0.16f, 0.01f);
  EXPECT_GT(b.hi.y - b.lo.y, 0.1f);
}

TEST(PlyLoader, HorseBinary) {
  OCT_MODEL_OR_SKIP(path, "horse.ply");
  Scene s;
  const double t = seconds_to_load(path.string(), s);
  RecordProperty("load_seconds", std::to_string(t));
  std::printf("horse.ply loaded in %.3f s\n", t);
  EXPECT_EQ(s.vertices.size(), 48485u);
  EXPECT_EQ(s.triangles.size(), 96966u);
  const Bounds b = s.bounds();
  const glm::vec3 centre = 0.5f * (b.lo + b.hi);
  const float extent = glm::length(b.hi - b.lo);
  EXPECT_LT(glm::length(centre), 0.1f * extent + 0.02f);
  EXPECT_NEAR(b.hi.y - b.lo.y, 0.18f, 0.03f);
}

TEST(ObjLoader, CornellBoxWithoutMtl) {
  OCT_MODEL_OR_SKIP(path, "CornellBox-Original.obj");
  const Scene s = load_obj(path.string());
  EXPECT_EQ(s.vertices.size(), 72u);
  EXPECT_EQ(s.triangles.size(), 36u);
  expect_bounds_near(s.bounds(), {-1, 0, -1}, {1, 2, 1}, 0.06f);
  // The .mtl is absent, so every face gets the default material.
  ASSERT_EQ(s.materials.size(), 1u);
  EXPECT_EQ(s.materials[0].name, "default");
  // The first face is the floor quad "f -4 -3 -2 -1" over vertices 0..3: fanned from its first
  // corner.
  EXPECT_EQ(triangle_list(s)[0], (std::array<std::uint32_t, 3>{0, 1, 2}));
  EXPECT_EQ(triangle_list(s)[1], (std::array<std::uint32_t, 3>{0, 2, 3}));
}

TEST(ObjLoader, Teapot) {
  OCT_MODEL_OR_SKIP(path, "teapot.obj");
  const Scene s = load_obj(path.string());
  EXPECT_EQ(s.vertices.size(), 3644u);
  EXPECT_EQ(s.triangles.size(), 6320u);
  expect_bounds_near(s.bounds(), {-3, 0, -2}, {3.43f, 3.15f, 2}, 0.05f);
}

TEST(ObjLoader, QuadsNegativeIndicesGroupsAndMaterials) {
  write_scratch("fixture.mtl",
                "newmtl red\nKa 0.1 0 0\nKd 0.8 0.1 0.1\nKs 0.5 0.5 0.5\nNs 64\n"
                "newmtl blue\nKa 0 0 0.1\nKd 0.1 0.1 0.9\nKs 0 0 0\nNs 8\nd 0.25\nNi 1.33\n");
  const auto path = write_scratch("fixture.obj",
                                  "mtllib fixture.mtl\n"
                                  "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                                  "g first\nusemtl red\n"
                                  "f 1 2 3 4\n"
                                  "v 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\nv 0.5 1.5 1\n"
                                  "vt 0.5 0.5\n"
                                  "g second\nusemtl blue\n"
                                  "f -5/1 -4/1 -3/1 -1/1 -2/1\n"
                                  "vn 0 0 2\n"
                                  "usemtl red\n"
                                  "f 1//1 5//1 6//1\n"
                                  "g third\nusemtl nosuch\n"
                                  "f 2 6 7\n");
  const Scene s = load_obj(path.string());
  ASSERT_EQ(s.vertices.size(), 9u);
  const std::vector<std::array<std::uint32_t, 3>> expected = {
      {0, 1, 2}, {0, 2, 3}, {4, 5, 6}, {4, 6, 8}, {4, 8, 7}, {0, 4, 5}, {1, 5, 6}};
  EXPECT_EQ(triangle_list(s), expected);
  auto material_of = [&](std::size_t t) { return s.materials[s.triangles[t].material]; };
  EXPECT_EQ(material_of(0).name, "red");
  EXPECT_EQ(material_of(1).name, "red");
  EXPECT_EQ(material_of(2).name, "blue");
  EXPECT_EQ(material_of(4).name, "blue");
  EXPECT_EQ(material_of(5).name, "red");
  EXPECT_EQ(material_of(6).name, "default");
  const Material red = material_of(0);
  EXPECT_EQ(red.diffuse, glm::vec3(0.8f, 0.1f, 0.1f));
  EXPECT_EQ(red.ambient, glm::vec3(0.1f, 0.0f, 0.0f));
  EXPECT_EQ(red.specular, glm::vec3(0.5f));
  EXPECT_EQ(red.shininess, 64.0f);
  const Material blue = material_of(2);
  EXPECT_FLOAT_EQ(blue.transparency, 0.75f);
  EXPECT_FLOAT_EQ(blue.ior, 1.33f);
  // Only the face with normal indices is smooth; its normal is stored unit length.
  ASSERT_EQ(s.normals.size(), 1u);
  EXPECT_EQ(s.normals[0], glm::vec3(0, 0, 1));
  for (std::size_t t = 0; t < s.triangles.size(); ++t)
    EXPECT_EQ(s.triangles[t].has_normals(), t == 5) << "triangle " << t;
}

TEST(ObjLoader, NormalsFromVnWithAbsoluteAndRelativeIndices) {
  const auto path = write_scratch("normals.obj",
                                  "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\n"
                                  "vn 0 0 1\nvn 0 0 3\nvn 1e-30 0 0\n"
                                  "f 1//1 2//2 3//3 4//1\n"   // a quad: two smooth triangles
                                  "f 1/1/-1 2/1/-2 3/1/-3\n"  // relative normal indices
                                  "f 1 2 3\n"                 // no normals: flat
                                  "f 1//1 2 3//2\n");         // a mixed face: flat
  const Scene s = load_obj(path.string());
  ASSERT_EQ(s.normals.size(), 3u);
  EXPECT_EQ(s.normals[0], glm::vec3(0, 0, 1));
  EXPECT_EQ(s.normals[1], glm::vec3(0, 0, 1));
  EXPECT_EQ(s.normals[2], glm::vec3(1, 0, 0));
  ASSERT_EQ(s.triangles.size(), 5u);
  auto normals_of = [&](std::size_t t) {
    const auto& n = s.triangles[t].n;
    return std::array<std::uint32_t, 3>{n[0], n[1], n[2]};
  };
  EXPECT_EQ(normals_of(0), (std::array<std::uint32_t, 3>{0, 1, 2}));
  EXPECT_EQ(normals_of(1), (std::array<std::uint32_t, 3>{0, 2, 0}));
  EXPECT_EQ(normals_of(2), (std::array<std::uint32_t, 3>{2, 1, 0}));
  EXPECT_FALSE(s.triangles[3].has_normals());
  EXPECT_FALSE(s.triangles[4].has_normals());
}

namespace {

// The Material an MTL material (its lines after newmtl) becomes, through an OBJ that uses it.
Material mtl_material(const std::string& lines) {
  write_scratch("m.mtl", "# one material\nnewmtl m\n" + lines);
  const auto obj =
      write_scratch("m.obj", "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl m\nf 1 2 3\n");
  const Scene s = load_obj(obj.string());
  EXPECT_EQ(s.materials.size(), 1u);
  return s.materials[s.triangles.at(0).material];
}

struct IllumRow {
  const char* what;
  const char* lines;
  glm::vec3 ambient, diffuse, specular;
  float reflectivity, transparency, ior;
};

}  // namespace

// One row per line of the illum table of docs/scene-format.md.
TEST(ObjLoader, MtlIllumMapping) {
  const glm::vec3 ka(0.1f, 0.2f, 0.3f), kd(0.4f, 0.5f, 0.6f), ks(0.2f, 0.4f, 0.9f);
  const std::string colours = "Ka 0.1 0.2 0.3\nKd 0.4 0.5 0.6\nKs 0.2 0.4 0.9\nNs 40\n";
  const glm::vec3 zero(0.0f);
  const float ks_mean = (0.2f + 0.4f + 0.9f) / 3.0f;
  const IllumRow rows[] = {
      {"0: flat colour Kd", "illum 0\n", kd, zero, zero, 0, 0, 1.5f},
      {"1: Lambert", "illum 1\n", ka, kd, zero, 0, 0, 1.5f},
      {"2: Phong", "illum 2\n", ka, kd, ks, 0, 0, 1.5f},
      {"no illum: as 2", "", ka, kd, ks, 0, 0, 1.5f},
      {"3: mirror", "illum 3\n", ka, kd, ks, ks_mean, 0, 1.5f},
      {"4: glass", "illum 4\nNi 1.6\n", ka, kd, ks, 0, 1, 1.6f},
      {"4 with d", "illum 4\nd 0.3\n", ka, kd, ks, 0, 0.7f, 1.5f},
      {"5: Fresnel mirror, as 3", "illum 5\n", ka, kd, ks, ks_mean, 0, 1.5f},
      {"6: refraction", "illum 6\nTr 0.4\nNi 1.33\n", ka, kd, ks, 0, 0.4f, 1.33f},
      {"7: refraction and Fresnel, d wins over Tr", "illum 7\nTr 0.9\nd 0.5\n", ka, kd, ks, 0, 0.5f,
       1.5f},
      {"8: reflection without ray tracing, as 2", "illum 8\n", ka, kd, ks, 0, 0, 1.5f},
      {"9: glass without ray-traced reflection", "illum 9\n", ka, kd, ks, 0, 1, 1.5f},
      {"10: shadow matte, as 2", "illum 10\n", ka, kd, ks, 0, 0, 1.5f},
      {"d applies to every model", "illum 2\nd -halo 0.25\n", ka, kd, ks, 0, 0.75f, 1.5f},
  };
  for (const auto& row : rows) {
    SCOPED_TRACE(row.what);
    const Material m = mtl_material(colours + row.lines);
    EXPECT_EQ(m.name, "m");
    EXPECT_EQ(m.ambient, row.ambient);
    EXPECT_EQ(m.diffuse, row.diffuse);
    EXPECT_EQ(m.specular, row.specular);
    EXPECT_EQ(m.shininess, 40.0f);
    EXPECT_FLOAT_EQ(m.reflectivity, row.reflectivity);
    EXPECT_FLOAT_EQ(m.transparency, row.transparency);
    EXPECT_FLOAT_EQ(m.ior, row.ior);
  }
}

TEST(ObjLoader, MtlDefaultsGreysAndClamping) {
  const Material defaults = mtl_material("");
  const Material plain;
  EXPECT_EQ(defaults.ambient, plain.ambient);
  EXPECT_EQ(defaults.diffuse, plain.diffuse);
  EXPECT_EQ(defaults.specular, plain.specular);
  EXPECT_EQ(defaults.shininess, plain.shininess);
  EXPECT_EQ(defaults.ior, plain.ior);
  EXPECT_EQ(mtl_material("Kd 0.3\n").diffuse, glm::vec3(0.3f));
  // A mirror's weight is at most 1 however bright its Ks.
  EXPECT_EQ(mtl_material("Ks 2 2 2\nillum 3\n").reflectivity, 1.0f);
  // illum 3 without Ks reflects with the default specular colour's weight.
  EXPECT_FLOAT_EQ(mtl_material("illum 3\n").reflectivity, 0.2f);
  // Unused statements are skipped.
  EXPECT_EQ(mtl_material("map_Kd wood.png\nKe 1 1 1\nTf 1 1 1\nKd 0.5 0.5 0.5 # grey\n").diffuse,
            glm::vec3(0.5f));
}

TEST(ObjLoader, MtlNextToABareObjFileName) {
  // An OBJ named without a folder finds its MTL in the working directory, not in "/".
  const auto dir = octrace::test::scratch_dir();
  write_scratch("bare.mtl", "newmtl red\nKd 1 0 0\n");
  write_scratch("bare.obj", "mtllib bare.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl red\nf 1 2 3\n");
  const auto cwd = std::filesystem::current_path();
  std::filesystem::current_path(dir);
  Scene s;
  EXPECT_NO_THROW(s = load_obj("bare.obj"));
  std::filesystem::current_path(cwd);
  ASSERT_EQ(s.triangles.size(), 1u);
  EXPECT_EQ(s.materials[s.triangles[0].material].name, "red");
}

TEST(ObjLoader, MissingMtlGivesDefaultMaterial) {
  const auto path = write_scratch(
      "nomtl.obj", "mtllib absent.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl gone\nf 1 2 3\n");
  const Scene s = load_obj(path.string());
  ASSERT_EQ(s.triangles.size(), 1u);
  ASSERT_EQ(s.materials.size(), 1u);
  EXPECT_EQ(s.materials[s.triangles[0].material].name, "default");
}
