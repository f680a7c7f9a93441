// Procedural scenes: the thesis's benchmark point cloud, the icosphere, boxes and the
// Cornell-like room. They need no files, so tests and benchmarks can always build them.
#include <array>
#include <cmath>
#include <string>
#include <unordered_map>
#include <vector>

#include "octrace/error.h"
#include "octrace/scenes.h"

namespace octrace {

std::uint64_t SplitMix64::next() {
  state += 0x9E3779B97F4A7C15ull;
  std::uint64_t z = state;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

std::uint32_t thesis_grid_size(std::uint32_t n) {
  // Integers only: a floating-point cube root may land one below an exact cube (cbrt(64) can be
  // 3.9999...), which would change the grid and therefore every cell of the benchmark cloud.
  const std::uint64_t target = 4ull * n;
  auto g = static_cast<std::uint64_t>(std::cbrt(static_cast<double>(target)));
  while (g > 0 && g * g * g >= target) --g;
  while (g * g * g < target) ++g;
  return static_cast<std::uint32_t>(g);
}

Scene make_thesis_points(std::uint32_t n, std::uint64_t seed) {
  Scene scene;
  scene.source = "builtin:points:" + std::to_string(n) + ":" + std::to_string(seed);
  if (n == 0) return scene;
  Material m;
  m.name = "thesis_points";
  m.diffuse = {0.8f, 0.55f, 0.25f};
  m.ambient = m.diffuse * 0.1f;
  const std::uint32_t material = scene.add_material(m);

  const std::uint64_t g = thesis_grid_size(n);
  const std::uint64_t cells = g * g * g;
  // G^3 is about 4N, so one bit per cell costs less than the spheres themselves.
  std::vector<bool> taken(cells, false);
  SplitMix64 rng{seed};
  scene.spheres.reserve(n);
  while (scene.spheres.size() < n) {
    const std::uint64_t c = rng.next() % cells;
    if (taken[c]) continue;
    taken[c] = true;
    const std::uint64_t i = c % g, j = (c / g) % g, k = c / (g * g);
    scene.spheres.push_back(
        Sphere{glm::vec3(static_cast<float>(i) + 0.5f, static_cast<float>(j) + 0.5f,
                         static_cast<float>(k) + 0.5f),
               0.5f, material});
  }
  scene.validate();
  return scene;
}

Scene make_subdivided_sphere(int subdivisions) {
  if (subdivisions < 0 || subdivisions > max_sphere_subdivisions)
    throw Error("sphere subdivisions must be in 0.." + std::to_string(max_sphere_subdivisions) +
                ", got " + std::to_string(subdivisions));
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<glm::dvec3> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                               {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                               {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  for (auto& p : v) p = glm::normalize(p);
  std::vector<std::array<std::uint32_t, 3>> faces = {
      {0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
      {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
      {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (int level = 0; level < subdivisions; ++level) {
    // Shared edges get one midpoint, so the sphere stays a closed, welded mesh.
    std::unordered_map<std::uint64_t, std::uint32_t> midpoints;
    auto midpoint = [&](std::uint32_t a, std::uint32_t b) {
      const std::uint64_t key = (static_cast<std::uint64_t>(std::min(a, b)) << 32) | std::max(a, b);
      auto [it, added] = midpoints.try_emplace(key, static_cast<std::uint32_t>(v.size()));
      if (added) v.push_back(glm::normalize(v[a] + v[b]));
      return it->second;
    };
    std::vector<std::array<std::uint32_t, 3>> next;
    next.reserve(faces.size() * 4);
    for (const auto& f : faces) {
      const std::uint32_t ab = midpoint(f[0], f[1]), bc = midpoint(f[1], f[2]),
                          ca = midpoint(f[2], f[0]);
      next.push_back({f[0], ab, ca});
      next.push_back({f[1], bc, ab});
      next.push_back({f[2], ca, bc});
      next.push_back({ab, bc, ca});
    }
    faces = std::move(next);
  }
  Scene scene;
  scene.source = "builtin:sphere:" + std::to_string(subdivisions);
  const std::uint32_t material = scene.add_material(Material{});
  scene.vertices.reserve(v.size());
  for (const auto& p : v) scene.vertices.emplace_back(p);
  // The exact surface normal of the unit sphere at a vertex is the vertex's direction, taken from
  // the double-precision point so that it is unit length to float rounding; shading with it hides
  // the facets.
  scene.normals.reserve(v.size());
  for (const auto& p : v) scene.normals.emplace_back(glm::normalize(p));
  scene.triangles.reserve(faces.size());
  for (const auto& f : faces) {
    Triangle t{{f[0], f[1], f[2]}, material};
    for (int k = 0; k < 3; ++k) t.n[k] = f[k];
    scene.triangles.push_back(t);
  }
  return scene;
}

namespace {

// Adds a box's 8 corners and 12 outward-facing (counter-clockwise seen from outside) triangles.
void add_box(Scene& scene, const glm::vec3& lo, const glm::vec3& hi, std::uint32_t material) {
  const auto base = static_cast<std::uint32_t>(scene.vertices.size());
  for (int c = 0; c < 8; ++c)
    scene.vertices.emplace_back((c & 1) ? hi.x : lo.x, (c & 2) ? hi.y : lo.y,
                                (c & 4) ? hi.z : lo.z);
  static constexpr std::uint32_t quads[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4},
                                                {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
  for (const auto& q : quads) {
    scene.triangles.push_back(Triangle{{base + q[0], base + q[1], base + q[2]}, material});
    scene.triangles.push_back(Triangle{{base + q[0], base + q[2], base + q[3]}, material});
  }
}

// Adds a quad a-b-c-d (counter-clockwise seen from the side it faces) as two triangles.
void add_quad(Scene& scene, const glm::vec3& a, const glm::vec3& b, const glm::vec3& c,
              const glm::vec3& d, std::uint32_t material) {
  const auto base = static_cast<std::uint32_t>(scene.vertices.size());
  scene.vertices.insert(scene.vertices.end(), {a, b, c, d});
  scene.triangles.push_back(Triangle{{base, base + 1, base + 2}, material});
  scene.triangles.push_back(Triangle{{base, base + 2, base + 3}, material});
}

Material matte(const std::string& name, const glm::vec3& colour) {
  Material m;
  m.name = name;
  m.diffuse = colour;
  m.ambient = colour * 0.12f;
  m.specular = glm::vec3(0.1f);
  m.shininess = 16.0f;
  return m;
}

}  // namespace

Scene make_box(const glm::vec3& lo, const glm::vec3& hi) {
  if (!(lo.x < hi.x && lo.y < hi.y && lo.z < hi.z))
    throw Error("box: every component of min must be below max");
  Scene scene;
  scene.source = "box";
  add_box(scene, lo, hi, scene.add_material(Material{}));
  scene.validate();
  return scene;
}

Scene make_boxes() {
  Scene scene;
  scene.source = "builtin:boxes";
  add_box(scene, {-3.0f, -0.1f, -3.0f}, {3.0f, 0.0f, 3.0f},
          scene.add_material(matte("boxes_floor", {0.7f, 0.7f, 0.7f})));
  add_box(scene, {-1.6f, 0.0f, -0.4f}, {-0.6f, 1.0f, 0.6f},
          scene.add_material(matte("boxes_red", {0.8f, 0.2f, 0.15f})));
  add_box(scene, {-0.3f, 0.0f, -1.2f}, {0.5f, 1.6f, -0.4f},
          scene.add_material(matte("boxes_blue", {0.2f, 0.35f, 0.8f})));
  add_box(scene, {0.7f, 0.0f, 0.2f}, {1.5f, 0.6f, 1.0f},
          scene.add_material(matte("boxes_yellow", {0.85f, 0.75f, 0.2f})));
  scene.validate();
  return scene;
}

Scene make_room() {
  Scene scene;
  scene.source = "builtin:room";
  const std::uint32_t white = scene.add_material(matte("room_white", {0.75f, 0.75f, 0.72f}));
  const std::uint32_t red = scene.add_material(matte("room_red", {0.65f, 0.06f, 0.05f}));
  const std::uint32_t green = scene.add_material(matte("room_green", {0.12f, 0.48f, 0.1f}));
  Material panel = matte("room_light", {0.9f, 0.9f, 0.85f});
  // The panel hangs above the point light and so only ever sees its back; a full ambient term
  // makes it read as the glowing source it stands for.
  panel.ambient = glm::vec3(1.0f);
  const std::uint32_t light = scene.add_material(panel);

  // The room spans x, z in [-1, 1] and y in [0, 2], open towards +z like the Cornell box; every
  // wall faces inwards.
  add_quad(scene, {-1, 0, 1}, {1, 0, 1}, {1, 0, -1}, {-1, 0, -1}, white);    // floor
  add_quad(scene, {-1, 2, -1}, {1, 2, -1}, {1, 2, 1}, {-1, 2, 1}, white);    // ceiling
  add_quad(scene, {-1, 0, -1}, {1, 0, -1}, {1, 2, -1}, {-1, 2, -1}, white);  // back wall
  add_quad(scene, {-1, 0, 1}, {-1, 0, -1}, {-1, 2, -1}, {-1, 2, 1}, red);    // left wall
  add_quad(scene, {1, 0, -1}, {1, 0, 1}, {1, 2, 1}, {1, 2, -1}, green);      // right wall
  add_quad(scene, {-0.25f, 1.98f, -0.25f}, {0.25f, 1.98f, -0.25f}, {0.25f, 1.98f, 0.25f},
           {-0.25f, 1.98f, 0.25f}, light);

  scene.lights.push_back(PointLight{{0.0f, 1.85f, 0.0f}, glm::vec3(1.0f)});
  scene.camera = Camera{{0.0f, 1.0f, 3.5f}, {0.0f, 1.0f, 0.0f}, {0.0f, 1.0f, 0.0f}, 40.0f};
  scene.validate();
  return scene;
}

}  // namespace octrace
