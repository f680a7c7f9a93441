// Wavefront OBJ with its MTL, read through tinyobjloader. tinyobjloader is lenient: it reads an
// unparsable number as 0, drops faces with fewer than three corners and only warns about indices
// out of range, all without a usable line number. A validating pre-pass over the `v` and `f` lines
// therefore runs first, so bad input is reported with its line before tinyobjloader sees it.
#include <tiny_obj_loader.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "octrace/error.h"
#include "octrace/scenes.h"
#include "read_file.h"

namespace octrace {

namespace {

bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r'; }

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

// Checks every vertex and face line; returns the number of faces, which must match what
// tinyobjloader produces.
std::size_t validate_obj_text(const std::string& path, const std::string& text) {
  struct ForwardRef {
    std::int64_t line;
    long long index;
  };
  std::vector<ForwardRef>
      positive_max;  // the largest 1-based index of each face, checked at the end
  long long vertex_count = 0;
  std::size_t faces = 0;
  std::int64_t line_no = 0;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t eol = text.find('\n', pos);
    if (eol == std::string::npos) eol = text.size();
    std::string_view rest(text.data() + pos, eol - pos);
    pos = eol + 1;
    ++line_no;
    auto fail = [&](const std::string& msg) { throw InputError(path, line_no, msg); };
    const std::string_view key = next_word(rest);
    if (key == "v") {
      int n = 0;
      for (std::string_view w = next_word(rest); !w.empty(); w = next_word(rest), ++n) {
        if (n >= 3) continue;  // w and vertex colours are tinyobjloader's business
        const char* first = w.data() + (w.size() > 1 && w[0] == '+' ? 1 : 0);
        double d = 0.0;
        const auto [p, ec] = std::from_chars(first, w.data() + w.size(), d);
        if (p != w.data() + w.size() || (ec != std::errc() && ec != std::errc::result_out_of_range))
          fail("cannot parse vertex coordinate '" + std::string(w) + "'");
        if (ec == std::errc::result_out_of_range || !std::isfinite(static_cast<float>(d)))
          fail("vertex coordinate '" + std::string(w) + "' is not a finite float");
      }
      if (n < 3) fail("vertex has " + std::to_string(n) + " coordinates, expected 3");
      ++vertex_count;
    } else if (key == "f") {
      int corners = 0;
      long long largest = 0;
      for (std::string_view w = next_word(rest); !w.empty(); w = next_word(rest), ++corners) {
        // v, v/vt, v//vn or v/vt/vn; only v is used, but tinyobjloader rejects a zero anywhere.
        std::string_view part = w;
        for (int k = 0; k < 3 && !part.empty(); ++k) {
          const std::size_t slash = part.find('/');
          const std::string_view num = part.substr(0, slash);
          part = slash == std::string_view::npos ? std::string_view() : part.substr(slash + 1);
          if (num.empty() && k > 0) continue;
          long long idx = 0;
          if (!parse_int(num, idx)) fail("cannot parse face corner '" + std::string(w) + "'");
          if (idx == 0)
            fail("face corner '" + std::string(w) + "' has index 0; OBJ indices start at 1");
          if (k > 0) continue;
          if (idx < 0) {
            // Relative indices count back from the last vertex defined so far.
            if (vertex_count + idx < 0)
              fail("relative vertex index " + std::to_string(idx) + " out of range: only " +
                   std::to_string(vertex_count) + " vertices precede this face");
          } else if (idx > largest) {
            largest = idx;
          }
        }
      }
      if (corners < 3) fail("face has " + std::to_string(corners) + " corners, fewer than 3");
      if (largest > 0) positive_max.push_back({line_no, largest});
      ++faces;
    }
  }
  for (const auto& ref : positive_max)
    if (ref.index > vertex_count)
      throw InputError(path, ref.line,
                       "vertex index " + std::to_string(ref.index) +
                           " out of range: the file has " + std::to_string(vertex_count) +
                           " vertices");
  return faces;
}

Material to_material(const tinyobj::material_t& m, std::size_t index) {
  Material out;
  out.name = m.name.empty() ? "mtl_" + std::to_string(index) : m.name;
  out.ambient = {m.ambient[0], m.ambient[1], m.ambient[2]};
  out.diffuse = {m.diffuse[0], m.diffuse[1], m.diffuse[2]};
  out.specular = {m.specular[0], m.specular[1], m.specular[2]};
  out.shininess = m.shininess;
  out.transparency = std::clamp(1.0f - m.dissolve, 0.0f, 1.0f);
  // tinyobjloader reports 1 when Ni is absent, which is no refraction at all; keep our default
  // then.
  if (m.ior > 1.0f) out.ior = m.ior;
  return out;
}

}  // namespace

Scene load_obj(const std::string& path) {
  const std::string text = scenes_detail::read_file(path);
  const std::size_t expected_faces = validate_obj_text(path, text);

  tinyobj::attrib_t attrib;
  std::vector<tinyobj::shape_t> shapes;
  std::vector<tinyobj::material_t> materials;
  std::string warn, err;
  const std::string base_dir = std::filesystem::path(path).parent_path().string() + "/";
  // triangulate = false: tinyobjloader may split a quad along either diagonal, but primitive ids
  // must follow the documented fan order, so the fans are made here.
  const bool ok =
      tinyobj::LoadObj(&attrib, &shapes, &materials, &warn, &err, path.c_str(), base_dir.c_str(),
                       /*triangulate=*/false);
  if (!ok) throw InputError(path, 0, "tinyobjloader: " + err);
  // A missing MTL file only puts a message into err; the faces then get the default material.

  Scene scene;
  scene.source = path;
  scene.vertices.reserve(attrib.vertices.size() / 3);
  for (std::size_t i = 0; i + 2 < attrib.vertices.size(); i += 3)
    scene.vertices.emplace_back(attrib.vertices[i], attrib.vertices[i + 1], attrib.vertices[i + 2]);

  std::vector<std::uint32_t> material_index(materials.size());
  for (std::size_t i = 0; i < materials.size(); ++i)
    material_index[i] = scene.add_material(to_material(materials[i], i));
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
      for (std::size_t k = 1; k + 1 < corners; ++k)
        scene.triangles.push_back(
            Triangle{{static_cast<std::uint32_t>(mesh.indices[offset].vertex_index),
                      static_cast<std::uint32_t>(mesh.indices[offset + k].vertex_index),
                      static_cast<std::uint32_t>(mesh.indices[offset + k + 1].vertex_index)},
                     material});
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
