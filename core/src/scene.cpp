#include "octrace/scene.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "octrace/error.h"
#include "octrace/kernel_types.h"

namespace octrace {

std::uint32_t Scene::add_material(const Material& m) {
  for (std::size_t i = 0; i < materials.size(); ++i)
    if (materials[i].name == m.name) return static_cast<std::uint32_t>(i);
  materials.push_back(m);
  return static_cast<std::uint32_t>(materials.size() - 1);
}

void Scene::append(const Scene& other, const glm::mat4& xf,
                   std::optional<std::uint32_t> material_override) {
  input_files.insert(input_files.end(), other.input_files.begin(), other.input_files.end());
  std::vector<std::uint32_t> remap(other.materials.size());
  for (std::size_t i = 0; i < other.materials.size(); ++i)
    remap[i] = material_override ? *material_override : add_material(other.materials[i]);
  auto material_of = [&](std::uint32_t m) -> std::uint32_t {
    if (material_override) return *material_override;
    return m < remap.size() ? remap[m] : add_material(Material{});
  };
  const auto base = static_cast<std::uint32_t>(vertices.size());
  vertices.reserve(vertices.size() + other.vertices.size());
  for (const auto& v : other.vertices) vertices.push_back(glm::vec3(xf * glm::vec4(v, 1.0f)));
  // Normals follow the inverse transpose, which keeps them perpendicular to the surface under a
  // non-uniform scale. A singular transform flattens the part, so its normals are dropped.
  const glm::mat3 linear(xf);
  const bool keep_normals = !other.normals.empty() && glm::determinant(linear) != 0.0f;
  const auto normal_base = static_cast<std::uint32_t>(normals.size());
  if (keep_normals) {
    const glm::mat3 normal_xf = glm::transpose(glm::inverse(linear));
    normals.reserve(normals.size() + other.normals.size());
    for (const auto& n : other.normals) normals.push_back(glm::normalize(normal_xf * n));
  }
  triangles.reserve(triangles.size() + other.triangles.size());
  for (const auto& t : other.triangles) {
    Triangle out{{t.v[0] + base, t.v[1] + base, t.v[2] + base}, material_of(t.material)};
    if (keep_normals && t.has_normals())
      for (int k = 0; k < 3; ++k) out.n[k] = t.n[k] + normal_base;
    triangles.push_back(out);
  }
  // A sphere stays a sphere only under a similarity; the largest axis scale keeps it covering.
  const float scale = std::max({glm::length(glm::vec3(xf[0])), glm::length(glm::vec3(xf[1])),
                                glm::length(glm::vec3(xf[2]))});
  spheres.reserve(spheres.size() + other.spheres.size());
  for (const auto& s : other.spheres)
    spheres.push_back(
        {glm::vec3(xf * glm::vec4(s.centre, 1.0f)), s.radius * scale, material_of(s.material)});
  for (const auto& l : other.lights)
    lights.push_back({glm::vec3(xf * glm::vec4(l.position, 1.0f)), l.color});
}

Bounds Scene::bounds() const {
  Bounds b;
  for (const auto& t : triangles)
    for (auto vi : t.v) b.grow(vertices[vi]);
  for (const auto& s : spheres) {
    b.grow(s.centre - glm::vec3(s.radius));
    b.grow(s.centre + glm::vec3(s.radius));
  }
  return b;
}

std::uint32_t Scene::features() const {
  std::uint32_t f = 0;
  if (!triangles.empty()) f |= OCT_FEATURE_TRIANGLES;
  if (!spheres.empty()) f |= OCT_FEATURE_SPHERES;
  // A black light adds nothing, so neither highlights nor shadows can come from it.
  const bool lit = std::any_of(lights.begin(), lights.end(),
                               [](const PointLight& l) { return l.color != glm::vec3(0.0f); });
  // One primitive cannot shadow itself: a lone triangle is flat and a lone sphere convex, so every
  // point they show lit sees the light. With two, one may stand between the light and the other.
  if (lit && prim_count() >= 2) f |= OCT_FEATURE_SHADOWS;
  // Only materials that some primitive uses can ask for an effect.
  std::vector<bool> used(materials.size(), false);
  for (const auto& t : triangles)
    if (t.material < used.size()) used[t.material] = true;
  for (const auto& s : spheres)
    if (s.material < used.size()) used[s.material] = true;
  for (std::size_t i = 0; i < materials.size(); ++i) {
    if (!used[i]) continue;
    const Material& m = materials[i];
    if (lit && m.specular != glm::vec3(0.0f)) f |= OCT_FEATURE_SPECULAR;
    if (m.reflectivity > 0.0f) f |= OCT_FEATURE_REFLECTION;
    if (m.transparency > 0.0f) f |= OCT_FEATURE_REFRACTION;
  }
  return f;
}

namespace {
bool finite3(const glm::vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

// In double, because the float length of a tiny but valid vector (components near 1e-30)
// underflows to zero while normalising it still gives a unit vector.
bool has_direction(const glm::vec3& v) { return glm::length(glm::dvec3(v)) > 0.0; }
}  // namespace

void Scene::validate() const {
  for (std::size_t i = 0; i < vertices.size(); ++i)
    if (!finite3(vertices[i]))
      throw InputError(source, 0, fmt::format("vertex {} has a NaN or infinite coordinate", i));
  for (std::size_t i = 0; i < normals.size(); ++i) {
    if (!finite3(normals[i]))
      throw InputError(source, 0, fmt::format("normal {} has a NaN or infinite component", i));
    if (!has_direction(normals[i]))
      throw InputError(source, 0, fmt::format("normal {} has zero length", i));
  }
  const auto nv = vertices.size();
  const auto nn = normals.size();
  const auto nm = materials.size();
  for (std::size_t i = 0; i < triangles.size(); ++i) {
    const auto& t = triangles[i];
    for (auto vi : t.v)
      if (vi >= nv)
        throw InputError(
            source, 0,
            fmt::format("triangle {} uses vertex {} but there are {} vertices", i, vi, nv));
    const int with_normal = (t.n[0] != kNoNormal) + (t.n[1] != kNoNormal) + (t.n[2] != kNoNormal);
    if (with_normal != 0 && with_normal != 3)
      throw InputError(source, 0,
                       fmt::format("triangle {} has normals at {} of its 3 corners; it needs all "
                                   "or none",
                                   i, with_normal));
    for (auto ni : t.n)
      if (ni != kNoNormal && ni >= nn)
        throw InputError(
            source, 0,
            fmt::format("triangle {} uses normal {} but there are {} normals", i, ni, nn));
    if (t.material >= nm)
      throw InputError(source, 0,
                       fmt::format("triangle {} uses material {} of {}", i, t.material, nm));
  }
  for (std::size_t i = 0; i < spheres.size(); ++i) {
    const auto& s = spheres[i];
    if (!finite3(s.centre))
      throw InputError(source, 0, fmt::format("sphere {} has a NaN or infinite centre", i));
    if (!std::isfinite(s.radius) || !(s.radius > 0.0f))
      throw InputError(source, 0, fmt::format("sphere {} has radius {}", i, s.radius));
    if (s.material >= nm)
      throw InputError(source, 0,
                       fmt::format("sphere {} uses material {} of {}", i, s.material, nm));
  }
  for (std::size_t i = 0; i < lights.size(); ++i)
    if (!finite3(lights[i].position) || !finite3(lights[i].color))
      throw InputError(source, 0, fmt::format("light {} has a NaN or infinite value", i));
  if (prim_count() > (OCT_PRIM_MATERIAL_MASK >> 1))
    throw InputError(source, 0,
                     fmt::format("{} primitives exceed the supported count", prim_count()));
}

void compute_vertex_normals(Scene& scene) {
  // The cross product's length is twice the triangle's area, so summing it weights by area.
  std::vector<glm::dvec3> sum(scene.vertices.size(), glm::dvec3(0.0));
  std::vector<double> magnitude(scene.vertices.size(), 0.0);
  const auto nv = scene.vertices.size();
  for (const auto& t : scene.triangles) {
    if (t.v[0] >= nv || t.v[1] >= nv || t.v[2] >= nv) continue;  // validate() reports these
    const glm::dvec3 a(scene.vertices[t.v[0]]), b(scene.vertices[t.v[1]]),
        c(scene.vertices[t.v[2]]);
    const glm::dvec3 face = glm::cross(b - a, c - a);
    for (auto vi : t.v) {
      sum[vi] += face;
      magnitude[vi] += glm::length(face);
    }
  }
  // A vertex on a sheet seen from both sides (or only on degenerate triangles) sums to nearly
  // nothing: the float vertices' rounding leaves a residue of order 1e-8 of the faces' total. A
  // direction made of that would be arbitrary, so such a vertex gets no normal.
  std::vector<std::uint32_t> normal_of(nv, kNoNormal);
  scene.normals.clear();
  for (std::size_t i = 0; i < nv; ++i) {
    const double len = glm::length(sum[i]);
    if (!(len > 1e-6 * magnitude[i]) || !std::isfinite(len)) continue;
    normal_of[i] = static_cast<std::uint32_t>(scene.normals.size());
    scene.normals.push_back(glm::vec3(sum[i] / len));
  }
  for (auto& t : scene.triangles) {
    const bool smooth = t.v[0] < nv && t.v[1] < nv && t.v[2] < nv &&
                        normal_of[t.v[0]] != kNoNormal && normal_of[t.v[1]] != kNoNormal &&
                        normal_of[t.v[2]] != kNoNormal;
    for (int k = 0; k < 3; ++k) t.n[k] = smooth ? normal_of[t.v[k]] : kNoNormal;
  }
}

void clear_normals(Scene& scene) {
  scene.normals.clear();
  for (auto& t : scene.triangles) t.n[0] = t.n[1] = t.n[2] = kNoNormal;
}

std::optional<NormalMode> parse_normal_mode(std::string_view text) {
  if (text == "file") return NormalMode::File;
  if (text == "computed") return NormalMode::Computed;
  if (text == "flat") return NormalMode::Flat;
  return std::nullopt;
}

void apply_normal_mode(Scene& scene, NormalMode mode) {
  switch (mode) {
    case NormalMode::File:
      break;
    case NormalMode::Computed:
      compute_vertex_normals(scene);
      break;
    case NormalMode::Flat:
      clear_normals(scene);
      break;
  }
}

namespace {
// Half the diagonal of the bounds, computed in double so that a tiny extent does not underflow
// when squared. A scene is framed at its own size however small: a floor of 1e-6 here once made
// a box scaled by 1e-8 a speck of a few pixels at most (issue 11). Only a scene without extent (a
// single point) gets a stand-in, relative to its distance from the origin so that the eye stays
// distinct from the target in float.
float framing_radius(const Bounds& b) {
  const glm::dvec3 d = glm::dvec3(b.hi) - glm::dvec3(b.lo);
  const auto r = static_cast<float>(0.5 * std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z));
  if (r >= std::numeric_limits<float>::min()) return r;
  const glm::vec3 c = 0.5f * (b.lo + b.hi);
  return std::max({1e-6f, 1e-3f * std::fabs(c.x), 1e-3f * std::fabs(c.y), 1e-3f * std::fabs(c.z)});
}
}  // namespace

Camera default_camera_for(const Bounds& b) {
  Camera c;
  if (b.empty()) return c;
  const glm::vec3 centre = 0.5f * (b.lo + b.hi);
  const float radius = framing_radius(b);
  c.fov_deg = 40.0f;
  const float dist = radius / std::tan(glm::radians(0.5f * c.fov_deg)) * 1.1f;
  c.target = centre;
  c.eye = centre + glm::vec3(0.0f, 0.0f, dist);
  c.up = glm::vec3(0.0f, 1.0f, 0.0f);
  return c;
}

PointLight default_light_for(const Bounds& b) {
  PointLight l;
  if (b.empty()) return l;
  const glm::vec3 centre = 0.5f * (b.lo + b.hi);
  const float radius = framing_radius(b);
  l.position = centre + radius * glm::vec3(1.5f, 2.5f, 3.0f);
  l.color = glm::vec3(1.0f);
  return l;
}

}  // namespace octrace
