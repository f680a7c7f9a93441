// The SCENE argument of the command line: builtin generators by name, or a file by extension.
#include <charconv>
#include <string>
#include <string_view>
#include <vector>

#include "octrace/error.h"
#include "octrace/file_io.h"
#include "octrace/scenes.h"
#include "read_file.h"

namespace octrace {

namespace {

std::vector<std::string_view> split_colons(std::string_view s) {
  std::vector<std::string_view> parts;
  for (;;) {
    const std::size_t c = s.find(':');
    parts.push_back(s.substr(0, c));
    if (c == std::string_view::npos) return parts;
    s.remove_prefix(c + 1);
  }
}

template <class T>
bool parse_decimal(std::string_view s, T& v) {
  if (s.empty()) return false;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  return ec == std::errc() && p == s.data() + s.size();
}

Scene load_builtin(const std::string& spec) {
  const auto parts = split_colons(spec);
  const std::string_view name = parts.size() > 1 ? parts[1] : std::string_view();
  auto fail = [&](const std::string& msg) -> void { throw InputError(spec, 0, msg); };
  auto arity = [&](std::size_t lo, std::size_t hi, const char* usage) {
    if (parts.size() < lo || parts.size() > hi) fail(std::string("expected ") + usage);
  };
  if (name == "default") {
    arity(2, 2, "builtin:default");
    return make_default_scene();
  }
  if (name == "points") {
    arity(3, 4, "builtin:points:N[:seed]");
    std::uint64_t n = 0, seed = 1;
    if (!parse_decimal(parts[2], n) || n < 1 || n > max_thesis_points)
      fail("N must be an integer in 1.." + std::to_string(max_thesis_points) + ", got '" +
           std::string(parts[2]) + "'");
    if (parts.size() == 4 && !parse_decimal(parts[3], seed))
      fail("seed must be a non-negative 64-bit integer, got '" + std::string(parts[3]) + "'");
    require_memory(spec, n * (sizeof(Sphere) + 4));
    return make_thesis_points(static_cast<std::uint32_t>(n), seed);
  }
  if (name == "sphere") {
    arity(2, 3, "builtin:sphere[:subdivisions]");
    int sub = 3;
    if (parts.size() == 3 &&
        (!parse_decimal(parts[2], sub) || sub < 0 || sub > max_sphere_subdivisions))
      fail("subdivisions must be an integer in 0.." + std::to_string(max_sphere_subdivisions) +
           ", got '" + std::string(parts[2]) + "'");
    return make_subdivided_sphere(sub);
  }
  if (name == "boxes") {
    arity(2, 2, "builtin:boxes");
    return make_boxes();
  }
  if (name == "room") {
    arity(2, 2, "builtin:room");
    return make_room();
  }
  fail("unknown builtin scene '" + std::string(name) +
       "' (known: builtin:default, builtin:points:N[:seed], builtin:sphere[:subdivisions], "
       "builtin:boxes, "
       "builtin:room)");
  return {};
}

}  // namespace

Scene load_scene(const std::string& spec) {
  Scene scene;
  if (spec.rfind("builtin:", 0) == 0) {
    scene = load_builtin(spec);
  } else {
    switch (scenes_detail::file_kind(spec)) {
      case scenes_detail::FileKind::obj:
        scene = load_obj(spec);
        break;
      case scenes_detail::FileKind::ply:
        scene = load_ply(spec);
        break;
      case scenes_detail::FileKind::json:
        scene = load_json_scene(spec);
        break;
      case scenes_detail::FileKind::unknown:
        throw InputError(
            spec, 0,
            "unknown scene format: expected a file ending in .json, .obj or .ply, or builtin:NAME");
    }
  }
  scene.source = spec;
  // An image of nothing is almost always a mistake (a wrong file, a mesh whose faces failed to
  // export), so it is reported rather than rendered black.
  if (scene.prim_count() == 0)
    throw InputError(spec, 0, "the scene has no triangles or points to render");
  // Framing and lighting are derived from the content only where the scene brings none, so a
  // scene file's own camera and lights are always respected.
  if (!scene.camera) scene.camera = default_camera_for(scene.bounds());
  if (scene.lights.empty()) scene.lights.push_back(default_light_for(scene.bounds()));
  return scene;
}

}  // namespace octrace
