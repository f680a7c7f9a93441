// Invalid input of every kind must be an InputError naming the file and the line (text formats)
// or the byte offset (binary PLY), never a crash or a silently wrong scene.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <bit>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "octrace/error.h"
#include "octrace/file_io.h"
#include "octrace/scenes.h"
#include "test_support.h"

using namespace octrace;
using octrace::test::write_scratch;

namespace {

// Runs `load` and returns the InputError message, failing the test when something else happens.
template <class F>
std::string input_error_of(F&& load) {
  try {
    load();
  } catch (const InputError& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected InputError, got another exception: " << e.what();
    return {};
  }
  ADD_FAILURE() << "expected InputError, nothing was thrown";
  return {};
}

// The message must start with the file and name the given line ("file:LINE: ...").
void expect_line(const std::string& msg, const std::string& file, int line,
                 const std::string& words = "") {
  EXPECT_EQ(msg.rfind(file + ":" + std::to_string(line) + ": ", 0), 0u) << msg;
  if (!words.empty()) EXPECT_NE(msg.find(words), std::string::npos) << msg;
}

// The message must start with the file and name the byte offset ("file: byte N: ...").
void expect_byte(const std::string& msg, const std::string& file, long long offset,
                 const std::string& words = "") {
  EXPECT_EQ(msg.rfind(file + ": byte " + std::to_string(offset) + ": ", 0), 0u) << msg;
  if (!words.empty()) EXPECT_NE(msg.find(words), std::string::npos) << msg;
}

const std::string kAsciiHeader =
    "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float "
    "z\n"
    "element face 1\nproperty list uchar int vertex_indices\nend_header\n";  // 9 lines

std::string ply_error(const std::string& name, const std::string& text) {
  const std::string path = write_scratch(name, text).string();
  return input_error_of([&] { load_ply(path); });
}

std::string binary_header(const char* endian, int vertices, int faces) {
  return std::string("ply\nformat binary_") + endian + "_endian 1.0\nelement vertex " +
         std::to_string(vertices) +
         "\nproperty float x\nproperty float y\nproperty float z\nelement face " +
         std::to_string(faces) + "\nproperty list uchar int vertex_indices\nend_header\n";
}

void put_f32(std::string& out, float v) {
  char b[4];
  std::memcpy(b, &v, 4);
  out.append(b, 4);
}
void put_i32(std::string& out, std::int32_t v) {
  char b[4];
  std::memcpy(b, &v, 4);
  out.append(b, 4);
}

// Three vertices and one triangle, little endian (the machines we run on are little endian).
std::string binary_triangle(int i0, int i1, int i2, float x0 = 0.0f) {
  std::string s = binary_header("little", 3, 1);
  const float xyz[9] = {x0, 0, 0, 1, 0, 0, 0, 1, 0};
  for (float v : xyz) put_f32(s, v);
  s += static_cast<char>(3);
  put_i32(s, i0);
  put_i32(s, i1);
  put_i32(s, i2);
  return s;
}

}  // namespace

static_assert(std::endian::native == std::endian::little,
              "the binary fixtures are written little endian");

TEST(PlyErrors, UnparsableAsciiValueNamesItsLine) {
  const auto p = write_scratch("bad.ply", "").string();
  expect_line(ply_error("bad.ply", kAsciiHeader + "0 0 0\n1 zero 0\n0 1 0\n3 0 1 2\n"), p, 11,
              "zero");
}

TEST(PlyErrors, NanAndInfCoordinatesNameTheirLine) {
  const auto p = write_scratch("nan.ply", "").string();
  expect_line(ply_error("nan.ply", kAsciiHeader + "0 0 0\n1 0 0\n0 nan 0\n3 0 1 2\n"), p, 12,
              "non-finite y");
  const auto q = write_scratch("inf.ply", "").string();
  expect_line(ply_error("inf.ply", kAsciiHeader + "inf 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"), q, 10,
              "non-finite x");
  const auto r = write_scratch("huge.ply", "").string();
  expect_line(ply_error("huge.ply", kAsciiHeader + "0 0 1e300\n1 0 0\n0 1 0\n3 0 1 2\n"), r, 10,
              "non-finite z");
}

TEST(PlyErrors, AsciiIndexOutOfRange) {
  const auto p = write_scratch("range.ply", "").string();
  expect_line(ply_error("range.ply", kAsciiHeader + "0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n"), p, 13,
              "out of range");
  const auto q = write_scratch("neg.ply", "").string();
  expect_line(ply_error("neg.ply", kAsciiHeader + "0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n"), q, 13,
              "out of range");
}

TEST(PlyErrors, AsciiLineWithTooFewOrTooManyValues) {
  const auto p = write_scratch("few.ply", "").string();
  expect_line(ply_error("few.ply", kAsciiHeader + "0 0 0\n1 0\n0 1 0\n3 0 1 2\n"), p, 11);
  const auto q = write_scratch("many.ply", "").string();
  expect_line(ply_error("many.ply", kAsciiHeader + "0 0 0\n1 0 0 7\n0 1 0\n3 0 1 2\n"), q, 11,
              "more values");
}

TEST(PlyErrors, AsciiFileShorterThanItsHeader) {
  const auto p = write_scratch("short.ply", "").string();
  expect_line(ply_error("short.ply", kAsciiHeader + "0 0 0\n1 0 0\n"), p, 11,
              "unexpected end of file");
}

TEST(PlyErrors, FaceWithTwoCorners) {
  const auto p = write_scratch("two.ply", "").string();
  expect_line(ply_error("two.ply", kAsciiHeader + "0 0 0\n1 0 0\n0 1 0\n2 0 1\n"), p, 13,
              "fewer than 3");
}

TEST(PlyErrors, HeaderProblemsNameTheirLine) {
  const auto a = write_scratch("magic.ply", "").string();
  expect_line(ply_error("magic.ply", "plx\nformat ascii 1.0\nend_header\n"), a, 1,
              "not a PLY file");
  const auto b = write_scratch("type.ply", "").string();
  expect_line(ply_error("type.ply",
                        "ply\nformat ascii 1.0\nelement vertex 1\nproperty float3 x\nend_header\n"),
              b, 4, "float3");
  const auto c = write_scratch("noend.ply", "").string();
  expect_line(ply_error("noend.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"),
              c, 4, "end_header");
  const auto d = write_scratch("fmt.ply", "").string();
  expect_line(ply_error("fmt.ply", "ply\nformat binary_middle_endian 1.0\nend_header\n"), d, 2,
              "binary_middle_endian");
  const auto e = write_scratch("count.ply", "").string();
  expect_line(ply_error("count.ply", "ply\nformat ascii 1.0\nelement vertex many\nend_header\n"), e,
              3);
  const auto f = write_scratch("noxyz.ply", "").string();
  expect_line(
      ply_error("noxyz.ply",
                "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n0\n"),
      f, 3, "x, y and z");
}

TEST(PlyErrors, BadNormalsNameTheirLineOrByte) {
  const std::string header =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nproperty float nx\nproperty float ny\nproperty float nz\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n";  // 12 lines
  const auto a = write_scratch("nzero.ply", "").string();
  expect_line(ply_error("nzero.ply", header + "0 0 0 0 0 1\n1 0 0 0 0 0\n0 1 0 0 0 1\n3 0 1 2\n"),
              a, 14, "vertex 1 has a zero-length normal");
  const auto b = write_scratch("nnan.ply", "").string();
  expect_line(ply_error("nnan.ply", header + "0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 nan 0 1\n3 0 1 2\n"),
              b, 15, "non-finite normal component nx");
  // Binary: a zero normal names the byte where its vertex starts, an infinite component its own.
  std::string bin =
      "ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
      "property float z\nproperty float nx\nproperty float ny\nproperty float nz\n"
      "element face 0\nproperty list uchar int vertex_indices\nend_header\n";
  const long long body = static_cast<long long>(bin.size());
  std::string zero = bin, inf = bin;
  for (float v : {0.f, 0.f, 0.f, 0.f, 0.f, 1.f, 1.f, 0.f, 0.f, 0.f, 0.f, 0.f}) put_f32(zero, v);
  for (float v : {0.f, 0.f, 0.f, 0.f, 0.f, 1.f, 1.f, 0.f, 0.f, 0.f, INFINITY, 0.f}) put_f32(inf, v);
  const auto c = write_scratch("bnzero.ply", "").string();
  expect_byte(ply_error("bnzero.ply", zero), c, body + 24, "vertex 1 has a zero-length normal");
  const auto d = write_scratch("bninf.ply", "").string();
  expect_byte(ply_error("bninf.ply", inf), d, body + 24 + 16, "non-finite normal component ny");
  // Header: a normal needs all three components, of a floating-point type.
  const auto e = write_scratch("npart.ply", "").string();
  expect_line(
      ply_error("npart.ply",
                "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                "property float z\nproperty float nx\nproperty float ny\nend_header\n0 0 0 0 1\n"),
      e, 3, "2 of the normal properties");
  const auto f = write_scratch("nint.ply", "").string();
  expect_line(
      ply_error("nint.ply",
                "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                "property float z\nproperty int nx\nproperty float ny\nproperty float nz\n"
                "end_header\n0 0 0 0 1 0\n"),
      f, 3, "nx (a normal component) must be float or double");
}

TEST(PlyErrors, BinaryIndexOutOfRangeNamesItsByte) {
  const std::string text = binary_triangle(0, 1, 7);
  const long long offset =
      static_cast<long long>(binary_header("little", 3, 1).size()) + 36 + 1 + 8;
  const auto p = write_scratch("brange.ply", "").string();
  expect_byte(ply_error("brange.ply", text), p, offset, "vertex index 7 out of range");
}

TEST(PlyErrors, BinaryNanNamesItsByte) {
  const std::string text = binary_triangle(0, 1, 2, std::numeric_limits<float>::quiet_NaN());
  const auto p = write_scratch("bnan.ply", "").string();
  expect_byte(ply_error("bnan.ply", text), p,
              static_cast<long long>(binary_header("little", 3, 1).size()), "non-finite x");
}

TEST(PlyErrors, TruncatedBinaryBody) {
  // The list count is there but the last index is cut short: only the lists reveal it.
  std::string text = binary_triangle(0, 1, 2);
  text.resize(text.size() - 2);
  const auto p = write_scratch("trunc.ply", "").string();
  const std::string msg = ply_error("trunc.ply", text);
  expect_byte(msg, p, static_cast<long long>(binary_header("little", 3, 1).size()) + 36 + 1 + 8,
              "truncated");
  EXPECT_NE(msg.find("'face'"), std::string::npos) << msg;
}

TEST(PlyErrors, HeaderClaimsMoreThanTheFileHolds) {
  std::string text = binary_header("big", 1000000, 5);
  for (int i = 0; i < 9; ++i) put_f32(text, 0.0f);
  const auto p = write_scratch("claims.ply", "").string();
  expect_byte(ply_error("claims.ply", text), p,
              static_cast<long long>(binary_header("big", 1000000, 5).size()), "declares at least");
}

TEST(PlyErrors, MissingFileAndNoVertices) {
  const std::string missing = (octrace::test::scratch_dir() / "nothere.ply").string();
  const std::string msg = input_error_of([&] { load_ply(missing); });
  EXPECT_EQ(msg.rfind(missing + ": ", 0), 0u) << msg;
  EXPECT_NE(msg.find("not found"), std::string::npos) << msg;
  const auto p = write_scratch("empty.ply", "").string();
  EXPECT_NE(
      ply_error("empty.ply",
                "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\n"
                "property float z\nend_header\n")
          .find(p),
      std::string::npos);
}

namespace {
std::string obj_error(const std::string& name, const std::string& text) {
  const std::string path = write_scratch(name, text).string();
  return input_error_of([&] { load_obj(path); });
}
}  // namespace

TEST(ObjErrors, UnparsableVertexLine) {
  const auto p = write_scratch("bad.obj", "").string();
  expect_line(obj_error("bad.obj", "v 0 0 0\nv 1 x 0\nv 0 1 0\nf 1 2 3\n"), p, 2, "'x'");
  const auto q = write_scratch("few.obj", "").string();
  expect_line(obj_error("few.obj", "v 0 0 0\nv 1 0\r\nv 0 1 0\nf 1 2 3\n"), q, 2, "2 coordinates");
}

TEST(ObjErrors, NanAndInfCoordinates) {
  const auto p = write_scratch("nan.obj", "").string();
  expect_line(obj_error("nan.obj", "v 0 0 0\nv 1 0 0\nv 0 nan 0\nf 1 2 3\n"), p, 3, "finite");
  const auto q = write_scratch("inf.obj", "").string();
  expect_line(obj_error("inf.obj", "v 0 0 0\r\nv 1 0 -inf\r\nv 0 1 0\r\nf 1 2 3\r\n"), q, 2,
              "finite");
}

TEST(ObjErrors, IndicesOutOfRange) {
  const auto p = write_scratch("range.obj", "").string();
  expect_line(obj_error("range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 2 4\n"), p, 5,
              "out of range");
  const auto q = write_scratch("rel.obj", "").string();
  expect_line(obj_error("rel.obj", "v 0 0 0\nv 1 0 0\nf -1 -2 -3\nv 0 1 0\n"), q, 3,
              "out of range");
  const auto r = write_scratch("zero.obj", "").string();
  expect_line(obj_error("zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n"), r, 4, "index 0");
  const auto s = write_scratch("word.obj", "").string();
  expect_line(obj_error("word.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 two 3\n"), s, 4, "'two'");
}

TEST(ObjErrors, FaceWithTwoCorners) {
  const auto p = write_scratch("two.obj", "").string();
  expect_line(obj_error("two.obj", "v 0 0 0\nv 1 0 0\nf 1 2\n"), p, 3, "fewer than 3");
}

TEST(ObjErrors, BadNormalsNameTheirLine) {
  const std::string tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  const auto a = write_scratch("vn_word.obj", "").string();
  expect_line(obj_error("vn_word.obj", tri + "vn 0 x 1\n"), a, 4,
              "cannot parse normal component 'x'");
  const auto b = write_scratch("vn_nan.obj", "").string();
  expect_line(obj_error("vn_nan.obj", tri + "vn 0 0 1\nvn 0 0 nan\n"), b, 5, "not a finite float");
  const auto c = write_scratch("vn_inf.obj", "").string();
  expect_line(obj_error("vn_inf.obj", tri + "vn 1e39 0 0\n"), c, 4, "not a finite float");
  const auto d = write_scratch("vn_two.obj", "").string();
  expect_line(obj_error("vn_two.obj", tri + "vn 0 1\n"), d, 4, "2 components");
  const auto e = write_scratch("vn_zero.obj", "").string();
  expect_line(obj_error("vn_zero.obj", tri + "vn 0 0 0\nf 1//1 2//1 3//1\n"), e, 4, "zero length");
  const auto f = write_scratch("vn_range.obj", "").string();
  expect_line(
      obj_error("vn_range.obj", tri + "vn 0 0 1\n\nf 1//1 2//2 3//1\nvn 0 1 0\nf 1//3 2//1 3//1\n"),
      f, 8, "normal index 3 out of range: the file has 2 normals");
  const auto g = write_scratch("vn_rel.obj", "").string();
  expect_line(obj_error("vn_rel.obj", tri + "vn 0 0 1\nf 1//-1 2//-2 3//-1\nvn 0 1 0\n"), g, 5,
              "relative normal index -2 out of range: only 1 normals precede this face");
  const auto h = write_scratch("vn_zeroidx.obj", "").string();
  expect_line(obj_error("vn_zeroidx.obj", tri + "vn 0 0 1\nf 1//0 2//1 3//1\n"), h, 5, "index 0");
}

namespace {
// The error of an OBJ that uses the MTL `text`, which must name the MTL file and line.
void expect_mtl_line(const std::string& text, int line, const std::string& words) {
  SCOPED_TRACE(text);
  const std::string mtl = write_scratch("bad.mtl", text).string();
  const std::string obj =
      write_scratch("uses.obj", "mtllib bad.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl m\nf 1 2 3\n")
          .string();
  expect_line(input_error_of([&] { load_obj(obj); }), mtl, line, words);
}
}  // namespace

TEST(ObjErrors, MtlBadValuesNameTheMtlFileAndLine) {
  expect_mtl_line("newmtl m\nKd 0.5 x 0.5\n", 2, "cannot parse Kd value 'x'");
  expect_mtl_line("newmtl m\n\nKa 0.5 0.5\n", 3, "Ka needs 1 or 3 values");
  expect_mtl_line("newmtl m\nKs -1 0 0\n", 2, "components must be >= 0");
  expect_mtl_line("newmtl m\nKd spectral wood.rfl 1\n", 2, "not supported");
  expect_mtl_line("newmtl m\nNs -3\n", 2, "Ns (shininess) must be in [0, 1000000]");
  expect_mtl_line("newmtl m\nNs 1 2\n", 2, "Ns needs 1 value, got 2");
  expect_mtl_line("newmtl m\nNi 0\n", 2, "Ni (index of refraction) must be in [0.001, 10]");
  expect_mtl_line("newmtl m\nd 1.5\n", 2, "d must be in [0, 1]");
  expect_mtl_line("newmtl m\nd -halo\n", 2, "d needs 1 value, got 0");
  expect_mtl_line("newmtl m\nTr nan\n", 2, "not a finite float");
  expect_mtl_line("newmtl m\nillum 11\n", 2, "illum must be an integer in 0..10");
  expect_mtl_line("newmtl m\nillum 2.5\n", 2, "illum must be an integer");
  expect_mtl_line("Kd 1 1 1\nnewmtl m\n", 1, "before any newmtl");
  expect_mtl_line("newmtl m\nnewmtl \n", 2, "newmtl needs a material name");
  expect_mtl_line("newmtl other\nKd 1 1 1\nnewmtl m\nKd 1 1 1\r\nNs 1e39\n", 5,
                  "not a finite float");
}

TEST(ObjErrors, MissingFile) {
  const std::string missing = (octrace::test::scratch_dir() / "nothere.obj").string();
  const std::string msg = input_error_of([&] { load_obj(missing); });
  EXPECT_EQ(msg.rfind(missing + ": ", 0), 0u) << msg;
}

TEST(SceneSpecErrors, UnknownFormatAndMissingFiles) {
  const std::string txt = write_scratch("scene.txt", "hello").string();
  const std::string msg = input_error_of([&] { load_scene(txt); });
  EXPECT_NE(msg.find(txt), std::string::npos) << msg;
  EXPECT_NE(msg.find("unknown scene format"), std::string::npos) << msg;
  for (const char* ext : {".ply", ".obj", ".json", ".PLY"}) {
    const std::string missing =
        (octrace::test::scratch_dir() / (std::string("gone") + ext)).string();
    const std::string m = input_error_of([&] { load_scene(missing); });
    EXPECT_EQ(m.rfind(missing + ": ", 0), 0u) << m;
  }
}

TEST(SceneSpecErrors, BadBuiltinNamesTheSpec) {
  for (const char* spec : {"builtin:points:0", "builtin:points:abc", "builtin:points:",
                           "builtin:points", "builtin:points:-5", "builtin:points:99999999999",
                           "builtin:points:10:x", "builtin:points:10:1:2", "builtin:sphere:9",
                           "builtin:sphere:-1", "builtin:nope", "builtin:", "builtin:room:1"}) {
    SCOPED_TRACE(spec);
    const std::string msg = input_error_of([&] { load_scene(spec); });
    EXPECT_EQ(msg.rfind(std::string(spec) + ": ", 0), 0u) << msg;
  }
}

// Issue 11: input that used to be accepted silently or reported without its file.

TEST(PlyErrors, PropertyDeclaredTwice) {
  const auto p = write_scratch("twice.ply", "").string();
  expect_line(ply_error("twice.ply",
                        "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float "
                        "y\nproperty float x\nproperty float z\nend_header\n0 0 0 0\n"),
              p, 6, "property 'x' of element 'vertex' is declared twice");
}

TEST(PlyErrors, AsciiValueOutsideItsType) {
  const auto p = write_scratch("uchar.ply", "").string();
  std::string body = "0 0 0\n1 0 0\n0 1 0\n259";
  for (int i = 0; i < 259; ++i) body += " 0";
  expect_line(ply_error("uchar.ply", kAsciiHeader + body + "\n"), p, 13,
              "list count '259' is outside the range of its type uchar");
  const auto q = write_scratch("int.ply", "").string();
  expect_line(ply_error("int.ply", kAsciiHeader + "0 0 0\n1 0 0\n0 1 0\n3 0 1 4294967296\n"), q, 13,
              "outside the range of its type int");
}

TEST(PlyErrors, OverflowingByteCountIsNamed) {
  std::string text = binary_header("little", 1, 1);
  text.replace(text.find("vertex 1"), 8, "vertex 18446744073709551615");
  const auto p = write_scratch("overflow.ply", "").string();
  const std::string msg = ply_error("overflow.ply", text);
  EXPECT_NE(msg.find("declares at least 2.21e+20 bytes"), std::string::npos) << msg;
}

TEST(ObjErrors, TextureIndicesAndExtraCornerParts) {
  const std::string tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\n";
  const auto a = write_scratch("vt_range.obj", "").string();
  expect_line(obj_error("vt_range.obj", tri + "f 1/1 2/2 3/1\n"), a, 5,
              "texture coordinate index 2 out of range: the file has 1 texture coordinates");
  const auto b = write_scratch("vt_rel.obj", "").string();
  expect_line(obj_error("vt_rel.obj", tri + "f 1/-2 2/1 3/1\n"), b, 5,
              "relative texture coordinate index -2 out of range");
  const auto c = write_scratch("vt_four.obj", "").string();
  expect_line(obj_error("vt_four.obj", tri + "f 1/1/1/1 2 3\n"), c, 5, "more than v/vt/vn");
  // In range, both are fine.
  const auto d = write_scratch("vt_ok.obj", tri + "vn 0 0 1\nf 1/1/1 2/1/1 3/-1/-1\n");
  EXPECT_NO_THROW(load_obj(d.string()));
}

TEST(ObjErrors, MtlValuesOutOfTheJsonRange) {
  expect_mtl_line("newmtl m\nNs 1e7\n", 2, "Ns (shininess) must be in [0, 1000000]");
  expect_mtl_line("newmtl m\nNi inf\n", 2, "not a finite float");
  expect_mtl_line("newmtl m\nKd 1 -nan 1\n", 2, "not a finite float");
  // Values the renderer does not use may not be NaN or infinite either.
  expect_mtl_line("newmtl m\nTf nan nan nan\n", 2, "Tf value 'nan' is not a finite float");
  expect_mtl_line("newmtl m\nKe inf 0 0\n", 2, "Ke value 'inf' is not a finite float");
  expect_mtl_line("newmtl m\nPr 0.5\nPm nan\n", 3, "Pm value 'nan'");
}

namespace {
std::string json_error(const std::string& name, const std::string& text) {
  const std::string path = write_scratch(name, text).string();
  return input_error_of([&] { load_json_scene(path); });
}
}  // namespace

TEST(JsonErrors, DuplicateKeysNameTheirLine) {
  const auto p = write_scratch("dup.json", "").string();
  expect_line(json_error("dup.json",
                         "{\n  \"objects\": [{\"type\": \"box\"}],\n  \"camera\": {\"eye\": [0, 0, "
                         "5],\n    \"target\": [0, 0, 0],\n    \"eye\": [0, 0, 9]}\n}\n"),
              p, 5, "duplicate key \"eye\"");
  // The same key in different objects is fine.
  const auto q = write_scratch(
      "nodup.json",
      R"({"objects": [{"type": "box", "comment": "a"}, {"type": "box", "comment": "b"}]})");
  EXPECT_NO_THROW(load_json_scene(q.string()));
}

TEST(JsonErrors, NumberOverflowNamesFileAndLine) {
  const auto p = write_scratch("big.json", "").string();
  expect_line(
      json_error("big.json", "{\n\"objects\": [{\"type\": \"box\",\n\"max\": [1e999, 1, 1]}]}"), p,
      3, "number overflow");
}

TEST(InputFiles, FifoAndOversizedFilesAreRefusedBeforeReading) {
  const auto fifo = octrace::test::scratch_dir() / "pipe.obj";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const std::string fifo_msg = input_error_of([&] { load_obj(fifo.string()); });
  EXPECT_EQ(fifo_msg.rfind(fifo.string() + ": is a FIFO", 0), 0u) << fifo_msg;
  const auto big = octrace::test::scratch_dir() / "big.json";
  { std::ofstream(big) << "{"; }
  std::filesystem::resize_file(big, std::uintmax_t{65} << 20);
  const std::string msg = input_error_of([&] { load_json_scene(big.string()); });
  EXPECT_NE(msg.find("more than the 64.0 MiB that a JSON scene may be"), std::string::npos) << msg;
}

TEST(InputFiles, PlyElementsMustFitTheMemoryBudget) {
  // 1000 vertices declared and present: what the reader reserves for them is checked first.
  std::string text =
      "ply\nformat ascii 1.0\nelement vertex 1000\nproperty float x\nproperty float y\nproperty "
      "float z\nend_header\n";
  for (int i = 0; i < 1000; ++i) text += std::to_string(i) + " 0 0\n";
  const auto path = write_scratch("budget.ply", text).string();
  octrace::set_memory_budget(8 << 10);
  std::string msg;
  try {
    load_ply(path);
  } catch (const ResourceError& e) {
    msg = e.what();
  }
  octrace::set_memory_budget(octrace::default_memory_budget());
  EXPECT_NE(msg.find(path + ": the 1000 instances of element 'vertex' needs"), std::string::npos)
      << msg;
  EXPECT_NO_THROW(load_ply(path));
}
