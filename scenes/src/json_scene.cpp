// The JSON scene format of docs/scene-format.md: a material table, objects (meshes from files,
// point clouds, procedural objects) with transforms, lights, background and camera. Keys are
// checked strictly, because a misspelt key silently ignored would render a different scene than
// the one the user wrote.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <glm/gtc/matrix_transform.hpp>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "octrace/error.h"
#include "octrace/file_io.h"
#include "octrace/scenes.h"
#include "read_file.h"

namespace octrace {

namespace {

using nlohmann::json;

class JsonSceneReader {
 public:
  explicit JsonSceneReader(const std::string& path) : path_(path) {}

  Scene read(const std::string& text) {
    const json doc = parse(text);
    expect_keys(doc, "the scene",
                {"materials", "objects", "lights", "background", "camera", "comment"});
    Scene scene;
    scene.source = path_;
    scene.input_files.push_back(path_);
    if (doc.contains("materials")) read_materials(doc["materials"], scene);
    if (!doc.contains("objects")) fail("the scene", "has no \"objects\" array");
    const json& objects = doc["objects"];
    if (!objects.is_array() || objects.empty()) fail("objects", "must be a non-empty array");
    for (std::size_t i = 0; i < objects.size(); ++i)
      read_object(objects[i], "objects[" + std::to_string(i) + "]", scene);
    // Procedural objects that bring their own light (the room) light the scene unless the file
    // has a "lights" array of its own, which replaces them.
    if (doc.contains("lights")) {
      const json& lights = doc["lights"];
      if (!lights.is_array()) fail("lights", "must be an array");
      scene.lights.clear();
      for (std::size_t i = 0; i < lights.size(); ++i)
        scene.lights.push_back(read_light(lights[i], "lights[" + std::to_string(i) + "]"));
    }
    if (doc.contains("background")) scene.background = colour(doc["background"], "background");
    if (doc.contains("camera")) scene.camera = read_camera(doc["camera"]);
    try {
      scene.validate();
    } catch (const InputError& e) {
      throw InputError(path_, 0, std::string("the scene is invalid: ") + e.what());
    }
    return scene;
  }

  std::vector<PathCamera> read_camera_path(const std::string& text) {
    const json doc = parse(text);
    expect_keys(doc, "the camera path", {"frames", "comment"});
    if (!doc.contains("frames")) fail("the camera path", "has no \"frames\" array");
    const json& frames = doc["frames"];
    if (!frames.is_array() || frames.empty()) fail("frames", "must be a non-empty array");
    if (frames.size() > kMaxCameraPathFrames)
      fail("frames", "has more than " + std::to_string(kMaxCameraPathFrames) + " frames");
    std::vector<PathCamera> out;
    for (std::size_t i = 0; i < frames.size(); ++i) {
      const json& f = frames[i];
      out.push_back(PathCamera{read_camera(f, "frames[" + std::to_string(i) + "]"),
                               f.contains("up"), f.contains("fov")});
    }
    return out;
  }

 private:
  [[noreturn]] void fail(const std::string& where, const std::string& msg) const {
    throw InputError(path_, 0, where + ": " + msg);
  }

  // Where the text's `ordinal`-th object key (1-based) starts, as a line number: the parse that
  // found it as a duplicate does not tell. A key is a string followed by ':'.
  static std::int64_t line_of_key(const std::string& text, std::size_t ordinal) {
    std::int64_t line = 1;
    std::size_t seen = 0;
    for (std::size_t i = 0; i < text.size(); ++i) {
      if (text[i] == '\n') ++line;
      if (text[i] != '"') continue;
      const std::int64_t start_line = line;
      for (++i; i < text.size() && text[i] != '"'; ++i) {
        if (text[i] == '\\')
          ++i;
        else if (text[i] == '\n')
          ++line;
      }
      std::size_t j = i + 1;
      while (j < text.size() && std::isspace(static_cast<unsigned char>(text[j]))) ++j;
      if (j < text.size() && text[j] == ':' && ++seen == ordinal) return start_line;
    }
    return 0;
  }

  static std::int64_t line_at(const std::string& text, std::size_t byte) {
    return 1 + std::count(text.begin(), text.begin() + std::min(byte, text.size()), '\n');
  }

  json parse(const std::string& text) const {
    // nlohmann keeps the last of two equal keys, silently; the callback sees every key and
    // refuses a repeat within one object.
    struct DuplicateKey {
      std::size_t ordinal;
      std::string key;
    };
    std::vector<std::set<std::string>> open_objects;
    std::size_t keys_seen = 0;
    const json::parser_callback_t refuse_duplicates = [&](int, json::parse_event_t event,
                                                          json& parsed) {
      if (event == json::parse_event_t::object_start) open_objects.emplace_back();
      if (event == json::parse_event_t::object_end && !open_objects.empty())
        open_objects.pop_back();
      if (event == json::parse_event_t::key) {
        ++keys_seen;
        const std::string key = parsed.get<std::string>();
        if (!open_objects.empty() && !open_objects.back().insert(key).second)
          throw DuplicateKey{keys_seen, key};
      }
      return true;
    };
    try {
      return json::parse(text, refuse_duplicates);
    } catch (const DuplicateKey& d) {
      throw InputError(path_, line_of_key(text, d.ordinal),
                       "duplicate key \"" + d.key +
                           "\": an object may give each key once (JSON readers keep only one)");
    } catch (const json::parse_error& e) {
      // nlohmann reports a byte position; a line and column are what an editor can jump to.
      const std::size_t byte = std::min<std::size_t>(e.byte, text.size());
      std::int64_t line = 1;
      std::size_t line_start = 0;
      for (std::size_t i = 0; i + 1 < byte; ++i) {
        if (text[i] == '\n') {
          ++line;
          line_start = i + 1;
        }
      }
      std::string what = e.what();
      // Drop nlohmann's own "[json.exception...] parse error at line L, column C: " prefix.
      const std::size_t column_at = what.find("column ");
      const std::size_t colon = what.find(": ", column_at == std::string::npos ? 0 : column_at);
      if (colon != std::string::npos) what = what.substr(colon + 2);
      const std::size_t column = byte > line_start ? byte - line_start : 1;
      throw InputError(path_, line,
                       "column " + std::to_string(column) + " (byte " + std::to_string(e.byte) +
                           "): JSON parse error: " + what);
    } catch (const json::exception& e) {
      // A number too large for a double ("number overflow parsing '1e999'") has no position;
      // its text does, the first time it occurs.
      std::string what = e.what();
      const std::size_t bracket = what.find("] ");
      if (bracket != std::string::npos) what = what.substr(bracket + 2);
      std::int64_t line = 0;
      const std::size_t q = what.find('\''), q2 = what.rfind('\'');
      if (q != std::string::npos && q2 > q + 1) {
        const std::size_t at = text.find(what.substr(q + 1, q2 - q - 1));
        if (at != std::string::npos) line = line_at(text, at);
      }
      throw InputError(path_, line, "JSON error: " + what);
    }
  }

  void expect_object(const json& v, const std::string& where) const {
    if (!v.is_object()) fail(where, "must be an object");
  }

  void expect_keys(const json& v, const std::string& where,
                   std::initializer_list<const char*> allowed) const {
    expect_object(v, where);
    for (const auto& item : v.items()) {
      // Not a structured binding: clang 14 cannot capture one in the lambda below.
      const std::string& key = item.key();
      if (std::none_of(allowed.begin(), allowed.end(), [&](const char* a) { return key == a; })) {
        std::string list;
        for (const char* a : allowed) list += std::string(list.empty() ? "" : ", ") + a;
        fail(where, "unknown key \"" + key + "\" (allowed: " + list + ")");
      }
    }
  }

  float number(const json& v, const std::string& where) const {
    if (!v.is_number()) fail(where, "must be a number");
    const double d = v.get<double>();
    if (!std::isfinite(static_cast<float>(d))) fail(where, "must be a finite float");
    return static_cast<float>(d);
  }

  std::uint64_t unsigned_integer(const json& v, const std::string& where) const {
    if (!v.is_number_unsigned()) fail(where, "must be a non-negative integer");
    return v.get<std::uint64_t>();
  }

  glm::vec3 vec3(const json& v, const std::string& where) const {
    if (!v.is_array() || v.size() != 3) fail(where, "must be an array of 3 numbers");
    return {number(v[0], where + "[0]"), number(v[1], where + "[1]"), number(v[2], where + "[2]")};
  }

  // A colour is [r, g, b] or one number for a grey.
  glm::vec3 colour(const json& v, const std::string& where) const {
    const glm::vec3 c = v.is_number() ? glm::vec3(number(v, where)) : vec3(v, where);
    if (c.x < 0.0f || c.y < 0.0f || c.z < 0.0f) fail(where, "colour components must be >= 0");
    return c;
  }

  float in_range(const json& v, const std::string& where, float lo, float hi) const {
    const float f = number(v, where);
    if (f < lo || f > hi)
      fail(where, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return f;
  }

  void read_materials(const json& table, Scene& scene) {
    expect_object(table, "materials");
    for (const auto& [name, m] : table.items()) {
      const std::string where = "materials." + name;
      expect_keys(m, where,
                  {"ambient", "diffuse", "specular", "shininess", "reflectivity", "transparency",
                   "ior", "comment"});
      Material mat;
      mat.name = name;
      if (m.contains("ambient")) mat.ambient = colour(m["ambient"], where + ".ambient");
      if (m.contains("diffuse")) mat.diffuse = colour(m["diffuse"], where + ".diffuse");
      if (m.contains("specular")) mat.specular = colour(m["specular"], where + ".specular");
      if (m.contains("shininess"))
        mat.shininess = in_range(m["shininess"], where + ".shininess", 0.0f, 1.0e6f);
      if (m.contains("reflectivity"))
        mat.reflectivity = in_range(m["reflectivity"], where + ".reflectivity", 0, 1);
      if (m.contains("transparency"))
        mat.transparency = in_range(m["transparency"], where + ".transparency", 0, 1);
      if (m.contains("ior")) mat.ior = in_range(m["ior"], where + ".ior", 1.0e-3f, 10.0f);
      materials_.push_back(name);
      scene.add_material(mat);
    }
  }

  glm::mat4 read_transform(const json& t, const std::string& where) const {
    expect_keys(t, where, {"translate", "rotate", "scale", "comment"});
    glm::vec3 scale(1.0f);
    if (t.contains("scale")) {
      scale = t["scale"].is_number() ? glm::vec3(number(t["scale"], where + ".scale"))
                                     : vec3(t["scale"], where + ".scale");
      if (scale.x == 0.0f || scale.y == 0.0f || scale.z == 0.0f)
        fail(where + ".scale", "must not be zero");
    }
    glm::mat4 rotation(1.0f);
    if (t.contains("rotate")) {
      const std::string rw = where + ".rotate";
      expect_keys(t["rotate"], rw, {"axis", "angle"});
      if (!t["rotate"].contains("axis") || !t["rotate"].contains("angle"))
        fail(rw, "needs \"axis\" and \"angle\"");
      const glm::vec3 axis = vec3(t["rotate"]["axis"], rw + ".axis");
      if (glm::length(axis) == 0.0f) fail(rw + ".axis", "must not be the zero vector");
      const float angle = number(t["rotate"]["angle"], rw + ".angle");
      rotation = glm::rotate(glm::mat4(1.0f), glm::radians(angle), glm::normalize(axis));
    }
    glm::vec3 translate(0.0f);
    if (t.contains("translate")) translate = vec3(t["translate"], where + ".translate");
    // Scale first, then rotate, then translate: M = T * R * S.
    return glm::translate(glm::mat4(1.0f), translate) * rotation *
           glm::scale(glm::mat4(1.0f), scale);
  }

  std::string resolve(const json& file, const std::string& where) const {
    if (!file.is_string() || file.get<std::string>().empty())
      fail(where, "must be a non-empty string");
    std::filesystem::path p = file.get<std::string>();
    if (p.is_relative()) p = std::filesystem::path(path_).parent_path() / p;
    return p.lexically_normal().string();
  }

  // Loads a referenced file; its own errors are reported inside this file's context.
  template <class Load>
  Scene load_nested(const std::string& where, Load&& load) const {
    try {
      return load();
    } catch (const InputError& e) {
      throw InputError(path_, 0, where + ": " + e.what());
    }
  }

  void read_object(const json& o, const std::string& where, Scene& scene) {
    expect_object(o, where);
    if (!o.contains("type") || !o["type"].is_string()) fail(where, "needs a string \"type\"");
    const std::string type = o["type"].get<std::string>();
    const std::string tw = where + " (" + type + ")";
    Scene part;
    if (type == "mesh") {
      expect_keys(o, tw, {"type", "file", "material", "transform", "normals", "comment"});
      if (!o.contains("file")) fail(tw, "needs \"file\"");
      const std::string file = resolve(o["file"], tw + ".file");
      part = load_nested(tw, [&] {
        if (scenes_detail::file_kind(file) == scenes_detail::FileKind::obj) return load_obj(file);
        if (scenes_detail::file_kind(file) == scenes_detail::FileKind::ply) return load_ply(file);
        throw InputError(file, 0, "a mesh file must end in .obj or .ply");
      });
      if (part.triangles.empty())
        fail(tw, file + " holds no triangles; use an object of type \"points\" for a cloud");
    } else if (type == "points") {
      expect_keys(o, tw, {"type", "file", "radius", "material", "transform", "comment"});
      if (!o.contains("file"))
        fail(tw, "needs \"file\" (a .ply); for generated points use type \"thesis_points\"");
      const std::string file = resolve(o["file"], tw + ".file");
      PlyOptions opts;
      if (o.contains("radius")) {
        opts.point_radius = number(o["radius"], tw + ".radius");
        if (!(opts.point_radius > 0.0f)) fail(tw + ".radius", "must be > 0");
      }
      part = load_nested(tw, [&] {
        if (scenes_detail::file_kind(file) != scenes_detail::FileKind::ply)
          throw InputError(file, 0, "a point cloud file must end in .ply");
        return load_ply(file, opts);
      });
      // The vertices of a mesh file serve as a cloud too; its faces are dropped.
      if (part.spheres.empty()) {
        float radius = opts.point_radius;
        if (radius == 0.0f)
          radius = std::max(0.005f * glm::length(part.bounds().hi - part.bounds().lo), 1.0e-6f);
        for (const auto& v : part.vertices) part.spheres.push_back(Sphere{v, radius, 0});
        part.triangles.clear();
        part.vertices.clear();
        part.normals.clear();
      }
    } else if (type == "thesis_points") {
      expect_keys(o, tw, {"type", "count", "seed", "material", "transform", "comment"});
      if (!o.contains("count")) fail(tw, "needs \"count\"");
      const std::uint64_t count = unsigned_integer(o["count"], tw + ".count");
      if (count < 1 || count > max_thesis_points)
        fail(tw + ".count", "must be in 1.." + std::to_string(max_thesis_points));
      const std::uint64_t seed = o.contains("seed") ? unsigned_integer(o["seed"], tw + ".seed") : 1;
      // The spheres, and the generator's table of taken cells (about 4 bytes per point).
      require_memory(path_ + ": " + tw + " of " + std::to_string(count) + " points",
                     count * (sizeof(Sphere) + 4));
      part = make_thesis_points(static_cast<std::uint32_t>(count), seed);
    } else if (type == "sphere") {
      expect_keys(o, tw, {"type", "subdivisions", "material", "transform", "normals", "comment"});
      std::uint64_t sub = 3;
      if (o.contains("subdivisions"))
        sub = unsigned_integer(o["subdivisions"], tw + ".subdivisions");
      if (sub > static_cast<std::uint64_t>(max_sphere_subdivisions))
        fail(tw + ".subdivisions", "must be in 0.." + std::to_string(max_sphere_subdivisions));
      part = make_subdivided_sphere(static_cast<int>(sub));
    } else if (type == "box") {
      expect_keys(o, tw, {"type", "min", "max", "material", "transform", "normals", "comment"});
      const glm::vec3 lo = o.contains("min") ? vec3(o["min"], tw + ".min") : glm::vec3(-0.5f);
      const glm::vec3 hi = o.contains("max") ? vec3(o["max"], tw + ".max") : glm::vec3(0.5f);
      if (!(lo.x < hi.x && lo.y < hi.y && lo.z < hi.z))
        fail(tw, "every component of \"min\" must be below \"max\"");
      part = make_box(lo, hi);
    } else if (type == "boxes" || type == "room") {
      expect_keys(o, tw, {"type", "material", "transform", "normals", "comment"});
      part = type == "room" ? make_room() : make_boxes();
    } else {
      fail(where, "unknown object type \"" + type +
                      "\" (known: mesh, points, thesis_points, sphere, box, boxes, room)");
    }

    // Point objects do not accept the key (expect_keys above), since spheres need no normals.
    if (o.contains("normals")) {
      const json& n = o["normals"];
      const std::optional<NormalMode> mode =
          n.is_string() ? parse_normal_mode(n.get<std::string>()) : std::nullopt;
      if (!mode) fail(tw + ".normals", "must be \"file\", \"computed\" or \"flat\"");
      apply_normal_mode(part, *mode);
    }
    const glm::mat4 xf = o.contains("transform") ? read_transform(o["transform"], tw + ".transform")
                                                 : glm::mat4(1.0f);
    std::optional<std::uint32_t> override_material;
    if (o.contains("material")) {
      const json& m = o["material"];
      if (!m.is_string()) fail(tw + ".material", "must be the name of an entry of \"materials\"");
      const std::string name = m.get<std::string>();
      if (std::find(materials_.begin(), materials_.end(), name) == materials_.end())
        fail(tw + ".material", "no material named \"" + name + "\" in \"materials\"");
      for (std::uint32_t i = 0; i < scene.materials.size(); ++i)
        if (scene.materials[i].name == name) override_material = i;
    }
    // append also carries the part's lights, transformed with it.
    scene.append(part, xf, override_material);
  }

  PointLight read_light(const json& l, const std::string& where) const {
    expect_keys(l, where, {"position", "color", "comment"});
    if (!l.contains("position")) fail(where, "needs \"position\"");
    PointLight light;
    light.position = vec3(l["position"], where + ".position");
    if (l.contains("color")) light.color = colour(l["color"], where + ".color");
    return light;
  }

  Camera read_camera(const json& c, const std::string& where = "camera") const {
    expect_keys(c, where, {"eye", "target", "up", "fov", "comment"});
    if (!c.contains("eye") || !c.contains("target")) fail(where, "needs \"eye\" and \"target\"");
    Camera cam;
    cam.eye = vec3(c["eye"], where + ".eye");
    cam.target = vec3(c["target"], where + ".target");
    if (c.contains("up")) cam.up = vec3(c["up"], where + ".up");
    if (c.contains("fov")) cam.fov_deg = number(c["fov"], where + ".fov");
    if (!(cam.fov_deg > 0.0f && cam.fov_deg < 180.0f))
      fail(where + ".fov", "must be between 0 and 180 degrees");
    const glm::vec3 dir = cam.target - cam.eye;
    if (glm::length(dir) == 0.0f) fail(where, "\"eye\" and \"target\" must differ");
    if (glm::length(glm::cross(dir, cam.up)) <= 1.0e-6f * glm::length(dir) * glm::length(cam.up))
      fail(where + ".up", "must not be zero or parallel to the view direction");
    return cam;
  }

  const std::string& path_;
  std::vector<std::string> materials_;  // names declared in the file's material table
};

}  // namespace

Scene load_json_scene(const std::string& path) {
  const std::string text =
      scenes_detail::read_file(path, scenes_detail::kMaxSceneTextBytes, "a JSON scene");
  return JsonSceneReader(path).read(text);
}

std::vector<PathCamera> load_camera_path(const std::string& path) {
  const std::string text =
      scenes_detail::read_file(path, scenes_detail::kMaxSceneTextBytes, "a camera path");
  return JsonSceneReader(path).read_camera_path(text);
}

}  // namespace octrace
