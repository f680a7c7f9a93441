// Scene loaders (OBJ + MTL via tinyobjloader, PLY written here, the JSON scene format of
// docs/scene-format.md) and procedural generators. Every loader validates what it returns
// (Scene::validate) and reports bad input as InputError naming the file and line or byte offset.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "octrace/scene.h"

namespace octrace {

Scene load_obj(const std::string& path);
Scene load_ply(const std::string& path);  // faces -> mesh; vertices without faces -> point cloud
Scene load_json_scene(const std::string& path);
// A camera path for `octrace render --frames-from` (docs/distributed.md): a JSON object
// {"frames": [camera, ...]} whose cameras have the keys of a JSON scene's "camera" (eye and
// target required, up and fov optional: a frame without them keeps the view's, that is the command
// line's or else the scene's). InputError naming the file, and the line where the JSON itself is
// malformed, for anything else.
struct PathCamera {
  Camera camera;  // up and fov hold Camera's defaults where the frame does not give them
  bool has_up = false, has_fov = false;
};
std::vector<PathCamera> load_camera_path(const std::string& path);
inline constexpr std::size_t kMaxCameraPathFrames = 1000000;

// Point radius for PLY files without faces: 0.5% of the bounding box diagonal unless given.
struct PlyOptions {
  float point_radius = 0.0f;  // 0: derive from the bounds
};
Scene load_ply(const std::string& path, const PlyOptions& opts);

// SCENE argument of the command line: a builtin name ("builtin:default", "builtin:points:N[:seed]",
// "builtin:sphere[:subdivisions]", "builtin:boxes", "builtin:room"), or a file ending in .json,
// .obj or .ply. Files without a camera get default_camera_for(bounds); files without lights get
// default_light_for(bounds). Throws InputError for an unknown format or builtin name.
Scene load_scene(const std::string& spec);

// The thesis's benchmark cloud, exactly: G = ceil(cbrt(4N)) cells per side, cell size 1, radius
// 0.5; cells drawn by splitmix64(seed): c = next() % G^3, rejected if taken, until N distinct
// cells; cell c has i = c % G, j = (c / G) % G, k = c / G^2 and centre (i+0.5, j+0.5, k+0.5);
// primitive id = order of acceptance.
Scene make_thesis_points(std::uint32_t n, std::uint64_t seed = 1);
// Largest N that load_scene and scene files accept for the thesis cloud (about 320 MiB of spheres).
inline constexpr std::uint32_t max_thesis_points = 1u << 24;
// G of make_thesis_points: the smallest G with G^3 >= 4N, computed with integers only.
std::uint32_t thesis_grid_size(std::uint32_t n);
// Largest level make_subdivided_sphere accepts (20 * 4^8 = 1,310,720 triangles).
inline constexpr int max_sphere_subdivisions = 8;
// Icosphere with the given subdivision level (0 = icosahedron), radius 1 at the origin.
Scene make_subdivided_sphere(int subdivisions);
// An axis-aligned box as 12 triangles.
Scene make_box(const glm::vec3& lo, const glm::vec3& hi);
// A few boxes on a floor.
Scene make_boxes();
// A Cornell-box-like room: floor, ceiling, back wall, red left and green right walls, a light.
Scene make_room();
// The built-in default scene: the room with a mirror, a glass sphere, boxes and a point-cloud
// sculpture; framed by its own camera and lit by its own lights.
Scene make_default_scene();

// splitmix64, exposed so tests and other tools can reproduce make_thesis_points.
struct SplitMix64 {
  std::uint64_t state;
  std::uint64_t next();
};

}  // namespace octrace
