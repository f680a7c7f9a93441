// Orbit, pan and zoom of the viewer's camera, and its command-line form (orbit_camera.h).
#include "orbit_camera.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <glm/glm.hpp>

namespace octrace::view {

namespace {

// v rotated by `a` radians about the unit axis k (Rodrigues).
glm::vec3 rotate(const glm::vec3& v, const glm::vec3& k, float a) {
  const float c = std::cos(a), s = std::sin(a);
  return v * c + glm::cross(k, v) * s + k * (glm::dot(k, v) * (1.0f - c));
}

std::string vec(const glm::vec3& v) { return fmt::format("{:.9g},{:.9g},{:.9g}", v.x, v.y, v.z); }

}  // namespace

Camera orbit(const Camera& c, float yaw, float pitch) {
  Camera r = c;
  const glm::vec3 up = glm::normalize(c.up);
  glm::vec3 offset = rotate(c.eye - c.target, up, yaw);
  const float dist = glm::length(offset);
  const glm::vec3 right = glm::normalize(glm::cross(-offset, up));
  const glm::vec3 pitched = rotate(offset, right, pitch);
  // About a degree from the pole: |cos| of the angle to the up vector below cos(1 degree).
  if (std::abs(glm::dot(pitched, up)) < 0.99985f * dist) offset = pitched;
  r.eye = c.target + offset;
  return r;
}

Camera pan(const Camera& c, float dx, float dy) {
  Camera r = c;
  const glm::vec3 offset = c.eye - c.target;
  const glm::vec3 forward = glm::normalize(-offset);
  const glm::vec3 right = glm::normalize(glm::cross(forward, glm::normalize(c.up)));
  const glm::vec3 cam_up = glm::cross(right, forward);
  const float height = 2.0f * glm::length(offset) *
                       std::tan(0.5f * glm::radians(std::clamp(c.fov_deg, 1e-3f, 179.0f)));
  const glm::vec3 shift = (right * dx + cam_up * dy) * height;
  r.eye += shift;
  r.target += shift;
  return r;
}

Camera zoom(const Camera& c, float steps) {
  Camera r = c;
  const glm::vec3 offset = c.eye - c.target;
  const float dist = glm::length(offset);
  const float min_dist = 1e-5f * (1.0f + glm::length(c.target));
  const float want = dist * std::pow(0.9f, steps);
  if (!(dist > 0.0f)) return r;
  r.eye = c.target + offset * (std::max(want, min_dist) / dist);
  return r;
}

std::string camera_cli_options(const Camera& c) {
  return fmt::format("--eye {} --target {} --up {} --fov {:.9g}", vec(c.eye), vec(c.target),
                     vec(c.up), c.fov_deg);
}

}  // namespace octrace::view
