// The host scene: triangle meshes (one shared vertex list plus index triples, with optional
// per-corner shading normals), point clouds (each point a sphere), Phong materials, point lights
// and an optional camera.
//
// Primitive ids, used by the kernel, the hits files and the tests: triangles first, in the order
// they were added (file order for loaded meshes), then spheres in the order they were added.
#pragma once

#include <cstdint>
#include <glm/glm.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace octrace {

struct Material {
  std::string name = "default";
  glm::vec3 ambient{0.05f};
  glm::vec3 diffuse{0.75f};
  glm::vec3 specular{0.2f};
  float shininess = 32.0f;
  float reflectivity = 0.0f;  // mirror weight, used by the effects issue
  float transparency = 0.0f;  // transmitted weight, used by the effects issue
  float ior = 1.5f;           // index of refraction
};

struct PointLight {
  glm::vec3 position{0.0f};
  glm::vec3 color{1.0f};
};

// Pinhole camera; fov is vertical, in degrees. Convention in docs/camera.md.
struct Camera {
  glm::vec3 eye{0.0f, 0.0f, 5.0f};
  glm::vec3 target{0.0f};
  glm::vec3 up{0.0f, 1.0f, 0.0f};
  float fov_deg = 45.0f;
};

// Marks a triangle corner without a shading normal (Triangle::n).
inline constexpr std::uint32_t kNoNormal = 0xffffffffu;

// n[] indexes Scene::normals per corner. A triangle has normals at all three corners or at none
// (validate() enforces it), so the kernel interpolates three or uses the geometric normal, never a
// mix. n comes after material with a default so that Triangle{{a, b, c}, material} still means a
// flat triangle.
struct Triangle {
  std::uint32_t v[3];
  std::uint32_t material;
  std::uint32_t n[3] = {kNoNormal, kNoNormal, kNoNormal};

  bool has_normals() const { return n[0] != kNoNormal; }
};

struct Sphere {
  glm::vec3 centre;
  float radius;
  std::uint32_t material;
};

struct Bounds {
  glm::vec3 lo{INFINITY};
  glm::vec3 hi{-INFINITY};
  bool empty() const { return !(lo.x <= hi.x && lo.y <= hi.y && lo.z <= hi.z); }
  void grow(const glm::vec3& p) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
};

class Scene {
 public:
  std::string source = "<scene>";  // file or generator name, for messages
  // Every file read to make the scene (the scene file, the meshes it names, their MTL files), so
  // that a command can refuse to write an output over one of them.
  std::vector<std::string> input_files;
  std::vector<glm::vec3> vertices;
  std::vector<glm::vec3> normals;  // shading normals, unit length, indexed by Triangle::n
  std::vector<Triangle> triangles;
  std::vector<Sphere> spheres;
  std::vector<Material> materials;  // a scene with primitives has at least one
  std::vector<PointLight> lights;
  std::optional<Camera> camera;
  glm::vec3 background{0.0f};

  std::size_t prim_count() const { return triangles.size() + spheres.size(); }

  // Index of a material with this name, adding it when absent.
  std::uint32_t add_material(const Material& m);

  // Appends another scene's primitives, with its vertices and sphere centres transformed by
  // `xf` (sphere radii by its largest axis scale, normals by the inverse transpose of its linear
  // part, renormalised); materials are merged by name unless `material_override` is set, in which
  // case every appended primitive gets that material.
  void append(const Scene& other, const glm::mat4& xf,
              std::optional<std::uint32_t> material_override = std::nullopt);

  Bounds bounds() const;

  // OCT_FEATURE_* bits derived from content (core/kernel/base/feature_bits.h), by the rules of
  // docs/scene-format.md ("Effects a scene calls for"): each primitive kind present; SHADOWS when
  // a light with a non-zero colour shines on at least two primitives; REFLECTION, REFRACTION and
  // SPECULAR when a material that some primitive uses has reflectivity > 0, transparency > 0 or a
  // non-zero specular colour (SPECULAR also needs a light with a non-zero colour).
  std::uint32_t features() const;

  // Throws InputError (file = source) on a NaN or Inf coordinate, a non-positive or non-finite
  // radius, a NaN, Inf or zero-length normal, a vertex, normal or material index out of range, or
  // a triangle with normals at some corners only.
  void validate() const;
};

// Replaces every shading normal with the area-weighted average of the geometric normals of the
// triangles sharing each vertex (one normal per vertex, every triangle smooth). A vertex whose
// triangles' normals cancel or vanish gets none, and the triangles using it stay flat.
void compute_vertex_normals(Scene& scene);

// Removes every shading normal: every triangle is shaded with its geometric normal.
void clear_normals(Scene& scene);

// Where shading normals come from: `--normals` on the command line and the JSON objects'
// "normals". File keeps what the input brings (flat where it brings none), Computed applies
// compute_vertex_normals, Flat applies clear_normals.
enum class NormalMode { File, Computed, Flat };
// "file", "computed" or "flat"; nullopt for anything else.
std::optional<NormalMode> parse_normal_mode(std::string_view text);
void apply_normal_mode(Scene& scene, NormalMode mode);

// A camera that frames the scene's bounds from the front (+z), and a light above and behind it;
// used for meshes and point clouds loaded without a scene file.
Camera default_camera_for(const Bounds& b);
PointLight default_light_for(const Bounds& b);

}  // namespace octrace
