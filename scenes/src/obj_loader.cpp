// Wavefront OBJ with its MTL, read through tinyobjloader. tinyobjloader is lenient: it reads an
// unparsable number as 0, drops faces with fewer than three corners and only warns about indices
// out of range, all without a usable line number. A validating pre-pass over the `v`, `vn` and `f`
// lines therefore runs first, so bad input is reported with its line before tinyobjloader sees it.
// MTL files are read here (MtlReader, handed to tinyobjloader for each `mtllib`), both to report
// bad values with their line and to know which keys a material gives, which the illum mapping of
// docs/scene-format.md depends on and tinyobjloader's material_t cannot tell.
#include <tiny_obj_loader.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "octrace/error.h"
#include "octrace/file_io.h"
#include "octrace/scenes.h"
#include "read_file.h"

namespace octrace {

namespace {

bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r'; }

// Hands out the lines of a text one at a time, numbered from 1 for error messages.
struct LineReader {
  const std::string& text;
  std::size_t pos = 0;
  std::int64_t line_no = 0;
  bool next(std::string_view& line) {
    if (pos >= text.size()) return false;
    std::size_t eol = text.find('\n', pos);
    if (eol == std::string::npos) eol = text.size();
    line = std::string_view(text.data() + pos, eol - pos);
    pos = eol + 1;
    ++line_no;
    return true;
  }
};

std::string_view next_word(std::string_view& rest) {
  std::size_t i = 0;
  while (i < rest.size() && is_blank(rest[i])) ++i;
  std::size_t j = i;
  while (j < rest.size() && !is_blank(rest[j])) ++j;
  const std::string_view word = rest.substr(i, j - i);
  rest.remove_prefix(j);
  return word;
}

bool parse_int(std::string_view s, long long& v) {
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  return ec == std::errc() && p == s.data() + s.size();
}

enum class Number { ok, unparsable, not_finite };

// A number as a finite float; from_chars takes no leading '+', which some writers emit.
Number parse_float(std::string_view w, float& out) {
  const char* first = w.data() + (w.size() > 1 && w[0] == '+' ? 1 : 0);
  double d = 0.0;
  const auto [p, ec] = std::from_chars(first, w.data() + w.size(), d);
  if (w.empty() || p != w.data() + w.size() ||
      (ec != std::errc() && ec != std::errc::result_out_of_range))
    return Number::unparsable;
  if (ec == std::errc::result_out_of_range || !std::isfinite(static_cast<float>(d)))
    return Number::not_finite;
  out = static_cast<float>(d);
  return Number::ok;
}

// Checks every vertex, texture coordinate, normal and face line; returns the number of faces,
// which must match what tinyobjloader produces.
std::size_t validate_obj_text(const std::string& path, const std::string& text) {
  struct ForwardRef {
    std::int64_t line;
    long long index;
  };
  // Per kind of index (0 vertex, 1 texture coordinate, 2 normal): how many are defined so far,
  // and the largest 1-based index of each face, checked once the counts are known.
  static constexpr const char* kWhat[3] = {"vertex", "texture coordinate", "normal"};
  static constexpr const char* kWhats[3] = {"vertices", "texture coordinates", "normals"};
  std::vector<ForwardRef> largest_of[3];
  long long count[3] = {0, 0, 0};
  std::size_t faces = 0;
  LineReader lines{text};
  std::string_view rest;
  while (lines.next(rest)) {
    const std::int64_t line_no = lines.line_no;
    auto fail = [&](const std::string& msg) { throw InputError(path, line_no, msg); };
    const std::string_view key = next_word(rest);
    if (key == "v" || key == "vn") {
      const char* what = key == "v" ? "vertex coordinate" : "normal component";
      glm::dvec3 xyz(0.0);
      int n = 0;
      for (std::string_view w = next_word(rest); !w.empty(); w = next_word(rest), ++n) {
        if (n >= 3) continue;  // w and vertex colours are tinyobjloader's business
        float f = 0.0f;
        const Number r = parse_float(w, f);
        if (r == Number::unparsable)
          fail(std::string("cannot parse ") + what + " '" + std::string(w) + "'");
        if (r == Number::not_finite)
          fail(std::string(what) + " '" + std::string(w) + "' is not a finite float");
        xyz[n] = f;
      }
      if (key == "v") {
        if (n < 3) fail("vertex has " + std::to_string(n) + " coordinates, expected 3");
        ++count[0];
      } else {
        if (n < 3) fail("normal has " + std::to_string(n) + " components, expected 3");
        if (!(glm::length(xyz) > 0.0)) fail("normal has zero length");
        ++count[2];
      }
    } else if (key == "vt") {
      // Texture coordinates are not used; they are counted so that face indices can be checked.
      ++count[1];
    } else if (key == "f") {
      int corners = 0;
      long long largest[3] = {0, 0, 0};
      for (std::string_view w = next_word(rest); !w.empty(); w = next_word(rest), ++corners) {
        // v, v/vt, v//vn or v/vt/vn; every index given must exist.
        std::string_view part = w;
        int k = 0;
        for (; k < 3 && !part.empty(); ++k) {
          const std::size_t slash = part.find('/');
          const std::string_view num = part.substr(0, slash);
          part = slash == std::string_view::npos ? std::string_view() : part.substr(slash + 1);
          if (num.empty() && k > 0) continue;
          long long idx = 0;
          if (!parse_int(num, idx)) fail("cannot parse face corner '" + std::string(w) + "'");
          if (idx == 0)
            fail("face corner '" + std::string(w) + "' has index 0; OBJ indices start at 1");
          if (idx < 0) {
            // Relative indices count back from the last one defined so far.
            if (count[k] + idx < 0)
              fail(std::string("relative ") + kWhat[k] + " index " + std::to_string(idx) +
                   " out of range: only " + std::to_string(count[k]) + " " + kWhats[k] +
                   " precede this face");
          } else if (idx > largest[k]) {
            largest[k] = idx;
          }
        }
        if (!part.empty()) fail("face corner '" + std::string(w) + "' has more than v/vt/vn");
      }
      if (corners < 3) fail("face has " + std::to_string(corners) + " corners, fewer than 3");
      for (int k = 0; k < 3; ++k)
        if (largest[k] > 0) largest_of[k].push_back({line_no, largest[k]});
      ++faces;
    }
  }
  for (int k : {0, 2, 1})
    for (const auto& ref : largest_of[k])
      if (ref.index > count[k])
        throw InputError(path, ref.line,
                         std::string(kWhat[k]) + " index " + std::to_string(ref.index) +
                             " out of range: the file has " + std::to_string(count[k]) + " " +
                             kWhats[k]);
  return faces;
}

// What one MTL material's lines say, before the illum mapping turns it into a Material.
struct MtlValues {
  std::string name;
  std::optional<glm::vec3> ka, kd, ks;
  std::optional<float> ns, ni, d, tr;
  std::optional<int> illum;
};

float mean(const glm::vec3& c) { return (c.x + c.y + c.z) / 3.0f; }

// The mapping table of docs/scene-format.md ("MTL materials"). Keys a material leaves out keep the
// Material defaults of scene.h, as in JSON scenes; a material without illum reads as illum 2.
Material material_from_mtl(const MtlValues& v) {
  Material m;
  m.name = v.name;
  if (v.ka) m.ambient = *v.ka;
  if (v.kd) m.diffuse = *v.kd;
  if (v.ks) m.specular = *v.ks;
  if (v.ns) m.shininess = *v.ns;
  if (v.ni) m.ior = *v.ni;
  // d wins over Tr when a material has both, as in tinyobjloader: d is the MTL standard and Tr an
  // exporter extension read as its complement.
  if (v.d)
    m.transparency = 1.0f - *v.d;
  else if (v.tr)
    m.transparency = *v.tr;
  switch (v.illum.value_or(2)) {
    case 0:  // colour on, ambient off: the flat colour Kd, lit or not
      m.ambient = m.diffuse;
      m.diffuse = glm::vec3(0.0f);
      m.specular = glm::vec3(0.0f);
      break;
    case 1:  // colour and ambient on: Lambert without highlights
      m.specular = glm::vec3(0.0f);
      break;
    case 3:  // reflection on, ray trace on
    case 5:  // the same with Fresnel, which opaque materials do not model here
      m.reflectivity = std::clamp(mean(m.specular), 0.0f, 1.0f);
      break;
    case 4:  // glass on, ray trace on
    case 6:  // refraction on, Fresnel off
    case 7:  // refraction on, Fresnel on
    case 9:  // glass on, ray trace off
      // These models are transparent by definition, so a material that does not say how much
      // lets all light through; the surface reflection of glass is the kernel's Fresnel term.
      if (!v.d && !v.tr) m.transparency = 1.0f;
      break;
    default:  // 2 highlight on; 8 reflection without ray tracing (a reflection map, not read
              // here); 10 shadows on invisible surfaces: all plain Phong
      break;
  }
  return m;
}

// Parses one MTL file: `newmtl`, and the values of Ka, Kd, Ks, Ns, Ni, d, Tr and illum, each
// checked with its line; every other statement (maps, Ke, Tf, ...) is skipped.
std::vector<MtlValues> parse_mtl(const std::string& path, const std::string& text) {
  std::vector<MtlValues> out;
  LineReader lines{text};
  std::string_view rest;
  while (lines.next(rest)) {
    const std::int64_t line_no = lines.line_no;
    auto fail = [&](const std::string& msg) { throw InputError(path, line_no, msg); };
    const std::string_view key = next_word(rest);
    if (key.empty() || key[0] == '#') continue;
    if (key == "newmtl") {
      // The name is the rest of the line, as tinyobjloader reads it.
      std::size_t b = 0, e = rest.size();
      while (b < e && is_blank(rest[b])) ++b;
      while (e > b && is_blank(rest[e - 1])) --e;
      if (b == e) fail("newmtl needs a material name");
      out.emplace_back().name = std::string(rest.substr(b, e - b));
      continue;
    }
    // Statements with numbers that the renderer does not use (emission, transmission filter, PBR
    // extensions): not mapped, but a NaN or an infinity in them is refused all the same, as it
    // would be in a used value, since it says the file is broken.
    static constexpr std::string_view kUnusedNumeric[] = {"Ke", "Tf",  "Pr",    "Pm",    "Ps",
                                                          "Pc", "Pcr", "aniso", "anisor"};
    if (std::find(std::begin(kUnusedNumeric), std::end(kUnusedNumeric), key) !=
        std::end(kUnusedNumeric)) {
      for (std::string_view w = next_word(rest); !w.empty() && w[0] != '#'; w = next_word(rest)) {
        float f = 0.0f;
        if (parse_float(w, f) == Number::not_finite)
          fail(std::string(key) + " value '" + std::string(w) + "' is not a finite float");
      }
      continue;
    }
    const bool colour = key == "Ka" || key == "Kd" || key == "Ks";
    const bool scalar = key == "Ns" || key == "Ni" || key == "d" || key == "Tr" || key == "illum";
    if (!colour && !scalar) continue;
    if (out.empty()) fail(std::string(key) + " before any newmtl belongs to no material");
    MtlValues& m = out.back();
    std::vector<std::string_view> words;
    for (std::string_view w = next_word(rest); !w.empty() && w[0] != '#'; w = next_word(rest))
      words.push_back(w);
    // d may carry the -halo option, which changes how dissolve varies over a surface; the
    // renderer has no such variation, so only the factor is used.
    if (key == "d" && !words.empty() && words[0] == "-halo") words.erase(words.begin());
    if (colour && !words.empty() && (words[0] == "spectral" || words[0] == "xyz"))
      fail(std::string(key) + " " + std::string(words[0]) +
           " colours are not supported; give r g b");
    std::vector<float> values;
    for (std::string_view w : words) {
      float f = 0.0f;
      const Number r = parse_float(w, f);
      if (r == Number::unparsable)
        fail("cannot parse " + std::string(key) + " value '" + std::string(w) + "'");
      if (r == Number::not_finite)
        fail(std::string(key) + " value '" + std::string(w) + "' is not a finite float");
      values.push_back(f);
    }
    if (colour) {
      // One value is a grey, as the MTL specification allows.
      if (values.size() != 1 && values.size() != 3)
        fail(std::string(key) + " needs 1 or 3 values (r g b), got " +
             std::to_string(values.size()));
      const glm::vec3 c =
          values.size() == 1 ? glm::vec3(values[0]) : glm::vec3(values[0], values[1], values[2]);
      if (c.x < 0.0f || c.y < 0.0f || c.z < 0.0f)
        fail(std::string(key) + " components must be >= 0");
      (key == "Ka" ? m.ka : key == "Kd" ? m.kd : m.ks) = c;
      continue;
    }
    if (values.size() != 1)
      fail(std::string(key) + " needs 1 value, got " + std::to_string(values.size()));
    const float x = values[0];
    if (key == "Ns") {
      // The bound of JSON materials' "shininess" (docs/scene-format.md).
      if (x < 0.0f || x > 1.0e6f) fail("Ns (shininess) must be in [0, 1000000]");
      m.ns = x;
    } else if (key == "Ni") {
      // The MTL specification's range for the optical density.
      if (x < 0.001f || x > 10.0f) fail("Ni (index of refraction) must be in [0.001, 10]");
      m.ni = x;
    } else if (key == "d" || key == "Tr") {
      if (x < 0.0f || x > 1.0f) fail(std::string(key) + " must be in [0, 1]");
      (key == "d" ? m.d : m.tr) = x;
    } else {
      if (x != std::floor(x) || x < 0.0f || x > 10.0f) fail("illum must be an integer in 0..10");
      m.illum = static_cast<int>(x);
    }
  }
  return out;
}

// Hands tinyobjloader the materials of each `mtllib` file, read and mapped by parse_mtl and
// material_from_mtl. tinyobjloader only needs the names, to resolve `usemtl`; the Materials are
// collected in `out` at the same indices.
class MtlReader : public tinyobj::MaterialReader {
 public:
  MtlReader(std::filesystem::path dir, std::vector<Material>& out, std::vector<std::string>& files)
      : dir_(std::move(dir)), out_(out), files_(files) {}

  bool operator()(const std::string& id, std::vector<tinyobj::material_t>* materials,
                  std::map<std::string, int>* names, std::string* warn, std::string*) override {
    const std::string path = (dir_ / id).string();
    // A missing MTL file is not an error: its faces get the material `default`. Anything else
    // that is not a regular file (a device, a FIFO, a directory) is refused before it is opened.
    const std::string reason = not_regular_file_reason(path);
    if (reason == "file not found") {
      if (warn) *warn += "material file " + path + " not found\n";
      return false;
    }
    const std::string text =
        scenes_detail::read_file(path, scenes_detail::kMaxSceneTextBytes, "an MTL file");
    files_.push_back(path);
    for (const MtlValues& v : parse_mtl(path, text)) {
      // The first material of a name wins, as in tinyobjloader and Scene::add_material.
      names->emplace(v.name, static_cast<int>(materials->size()));
      tinyobj::material_t named{};
      named.name = v.name;
      materials->push_back(named);
      out_.push_back(material_from_mtl(v));
    }
    return true;
  }

 private:
  std::filesystem::path dir_;
  std::vector<Material>& out_;
  std::vector<std::string>& files_;
};

}  // namespace

Scene load_obj(const std::string& path) {
  const std::string text = scenes_detail::read_file(path, UINT64_MAX, "an OBJ file");
  // tinyobjloader reads from a copy of the text and its attributes and indices take about as much
  // again as the text, so loading holds about three times the file at once.
  require_memory("loading " + path, 3 * static_cast<std::uint64_t>(text.size()));
  const std::size_t expected_faces = validate_obj_text(path, text);

  tinyobj::attrib_t attrib;
  std::vector<tinyobj::shape_t> shapes;
  std::vector<tinyobj::material_t> materials;
  std::vector<Material> mapped;  // the Material of each entry of `materials`
  std::string warn, err;
  // MTL paths are relative to the OBJ's folder (the working directory for a bare file name).
  std::vector<std::string> files{path};
  MtlReader mtl_reader(std::filesystem::path(path).parent_path(), mapped, files);
  std::istringstream in(text);
  // triangulate = false: tinyobjloader may split a quad along either diagonal, but primitive ids
  // must follow the documented fan order, so the fans are made here.
  const bool ok = tinyobj::LoadObj(&attrib, &shapes, &materials, &warn, &err, &in, &mtl_reader,
                                   /*triangulate=*/false);
  if (!ok) throw InputError(path, 0, "tinyobjloader: " + err);
  // A missing MTL file only puts a message into warn; the faces then get the default material.

  Scene scene;
  scene.source = path;
  scene.input_files = std::move(files);
  scene.vertices.reserve(attrib.vertices.size() / 3);
  for (std::size_t i = 0; i + 2 < attrib.vertices.size(); i += 3)
    scene.vertices.emplace_back(attrib.vertices[i], attrib.vertices[i + 1], attrib.vertices[i + 2]);
  // Normals are stored unit length; the pre-pass refused zero ones. Double keeps a tiny but valid
  // normal from underflowing while it is normalised.
  scene.normals.reserve(attrib.normals.size() / 3);
  for (std::size_t i = 0; i + 2 < attrib.normals.size(); i += 3)
    scene.normals.emplace_back(glm::normalize(
        glm::dvec3(attrib.normals[i], attrib.normals[i + 1], attrib.normals[i + 2])));

  std::vector<std::uint32_t> material_index(materials.size());
  for (std::size_t i = 0; i < materials.size(); ++i)
    material_index[i] = scene.add_material(mapped.at(i));
  std::optional<std::uint32_t> fallback;

  std::size_t faces = 0;
  for (const auto& shape : shapes) {
    const auto& mesh = shape.mesh;
    std::size_t offset = 0;
    for (std::size_t f = 0; f < mesh.num_face_vertices.size(); ++f, ++faces) {
      const std::size_t corners = mesh.num_face_vertices[f];
      const int mid = f < mesh.material_ids.size() ? mesh.material_ids[f] : -1;
      std::uint32_t material;
      if (mid >= 0 && static_cast<std::size_t>(mid) < materials.size()) {
        material = material_index[mid];
      } else {
        if (!fallback) fallback = scene.add_material(Material{});
        material = *fallback;
      }
      for (std::size_t k = 1; k + 1 < corners; ++k) {
        const tinyobj::index_t* corner[3] = {&mesh.indices[offset], &mesh.indices[offset + k],
                                             &mesh.indices[offset + k + 1]};
        Triangle t{{static_cast<std::uint32_t>(corner[0]->vertex_index),
                    static_cast<std::uint32_t>(corner[1]->vertex_index),
                    static_cast<std::uint32_t>(corner[2]->vertex_index)},
                   material};
        // A triangle is smooth only when all three of its corners name a normal; a face that
        // mixes corners with and without one is shaded flat where it lacks them.
        if (corner[0]->normal_index >= 0 && corner[1]->normal_index >= 0 &&
            corner[2]->normal_index >= 0)
          for (int c = 0; c < 3; ++c) t.n[c] = static_cast<std::uint32_t>(corner[c]->normal_index);
        scene.triangles.push_back(t);
      }
      offset += corners;
    }
  }
  if (faces != expected_faces)
    throw InputError(path, 0,
                     "tinyobjloader read " + std::to_string(faces) + " faces where the file has " +
                         std::to_string(expected_faces));
  if (scene.materials.empty()) scene.add_material(Material{});
  scene.validate();
  return scene;
}

}  // namespace octrace
