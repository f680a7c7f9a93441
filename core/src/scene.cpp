#include "octrace/scene.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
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
  triangles.reserve(triangles.size() + other.triangles.size());
  for (const auto& t : other.triangles)
    triangles.push_back({{t.v[0] + base, t.v[1] + base, t.v[2] + base}, material_of(t.material)});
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
  // Only materials that some primitive uses can ask for an effect.
  std::vector<bool> used(materials.size(), false);
  for (const auto& t : triangles)
    if (t.material < used.size()) used[t.material] = true;
  for (const auto& s : spheres)
    if (s.material < used.size()) used[s.material] = true;
  for (std::size_t i = 0; i < materials.size(); ++i) {
    if (!used[i]) continue;
    const Material& m = materials[i];
    if (m.specular != glm::vec3(0.0f)) f |= OCT_FEATURE_SPECULAR;
    if (m.reflectivity > 0.0f) f |= OCT_FEATURE_REFLECTION;
    if (m.transparency > 0.0f) f |= OCT_FEATURE_REFRACTION;
  }
  if (!lights.empty() && prim_count() > 0) f |= OCT_FEATURE_SHADOWS;
  return f;
}

namespace {
bool finite3(const glm::vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}
}  // namespace

void Scene::validate() const {
  for (std::size_t i = 0; i < vertices.size(); ++i)
    if (!finite3(vertices[i]))
      throw InputError(source, 0, fmt::format("vertex {} has a NaN or infinite coordinate", i));
  const auto nv = vertices.size();
  const auto nm = materials.size();
  for (std::size_t i = 0; i < triangles.size(); ++i) {
    const auto& t = triangles[i];
    for (auto vi : t.v)
      if (vi >= nv)
        throw InputError(
            source, 0,
            fmt::format("triangle {} uses vertex {} but there are {} vertices", i, vi, nv));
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

Camera default_camera_for(const Bounds& b) {
  Camera c;
  if (b.empty()) return c;
  const glm::vec3 centre = 0.5f * (b.lo + b.hi);
  const float radius = std::max(0.5f * glm::length(b.hi - b.lo), 1e-6f);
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
  const float radius = std::max(0.5f * glm::length(b.hi - b.lo), 1e-6f);
  l.position = centre + radius * glm::vec3(1.5f, 2.5f, 3.0f);
  l.color = glm::vec3(1.0f);
  return l;
}

}  // namespace octrace
