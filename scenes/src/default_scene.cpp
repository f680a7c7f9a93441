// The built-in default scene. It is what `octrace` renders without a scene argument, so it shows
// every primitive kind and calls for every effect the renderer knows: shadows on the floor, a
// mirror that reflects the room, a smooth glass ball that refracts it, highlights. It still reads
// well as plain Phong where an effect is not simulated (--features).
#include <cmath>
#include <glm/gtc/matrix_transform.hpp>

#include "octrace/scenes.h"

namespace octrace {

namespace {

glm::mat4 placed(const glm::vec3& at, float yaw_deg, const glm::vec3& scale = glm::vec3(1.0f)) {
  glm::mat4 m = glm::translate(glm::mat4(1.0f), at);
  m = glm::rotate(m, glm::radians(yaw_deg), glm::vec3(0.0f, 1.0f, 0.0f));
  return glm::scale(m, scale);
}

Material shiny(const std::string& name, const glm::vec3& diffuse, float specular, float shininess) {
  Material m;
  m.name = name;
  m.diffuse = diffuse;
  m.ambient = diffuse * 0.12f;
  m.specular = glm::vec3(specular);
  m.shininess = shininess;
  return m;
}

}  // namespace

Scene make_default_scene() {
  Scene scene = make_room();
  scene.source = "builtin:default";

  // A mirror standing in the back right corner, turned 35 degrees towards the left wall. Facing
  // the camera square on it would show the open front of the room and the black beyond; turned,
  // it shows the lit red wall, the tall block and the floor. It is dark and glossy so that it
  // still reads as a pane of glass where reflection rays are not traced.
  Material mirror = shiny("mirror", {0.12f, 0.13f, 0.15f}, 0.9f, 200.0f);
  mirror.reflectivity = 0.9f;
  const Scene pane = make_box({-0.36f, -0.5f, -0.01f}, {0.36f, 0.5f, 0.01f});
  scene.append(pane, placed({0.52f, 1.3f, -0.77f}, -35.0f), scene.add_material(mirror));

  // The two Cornell blocks, turned towards each other.
  const std::uint32_t tall =
      scene.add_material(shiny("tall_box", {0.55f, 0.6f, 0.75f}, 0.3f, 48.0f));
  const std::uint32_t short_box =
      scene.add_material(shiny("short_box", {0.78f, 0.74f, 0.66f}, 0.2f, 24.0f));
  scene.append(make_box({-0.3f, 0.0f, -0.3f}, {0.3f, 1.2f, 0.3f}),
               placed({-0.4f, 0.0f, -0.4f}, 20.0f), tall);
  scene.append(make_box({-0.3f, 0.0f, -0.3f}, {0.3f, 0.6f, 0.3f}),
               placed({0.42f, 0.0f, 0.25f}, -18.0f), short_box);

  // A glass ball on the floor at the front left.
  Material glass = shiny("glass", {0.55f, 0.66f, 0.75f}, 0.9f, 128.0f);
  glass.transparency = 0.9f;
  glass.ior = 1.5f;
  scene.append(make_subdivided_sphere(3), placed({-0.5f, 0.24f, 0.45f}, 0.0f, glm::vec3(0.24f)),
               scene.add_material(glass));

  // The point-cloud sculpture: a double helix of small balls standing on the short block.
  const std::uint32_t gold =
      scene.add_material(shiny("sculpture_gold", {0.85f, 0.62f, 0.2f}, 0.7f, 64.0f));
  const glm::vec3 base(0.42f, 0.62f, 0.25f);
  constexpr int per_strand = 48;
  for (int strand = 0; strand < 2; ++strand) {
    for (int i = 0; i < per_strand; ++i) {
      const float angle = 0.38f * static_cast<float>(i) + 3.14159265f * static_cast<float>(strand);
      const glm::vec3 p = base + glm::vec3(0.14f * std::cos(angle), 0.0125f * static_cast<float>(i),
                                           0.14f * std::sin(angle));
      scene.spheres.push_back(Sphere{p, 0.028f, gold});
    }
  }

  // The room's ceiling light plus a dim fill beside the camera, so faces turned away from the
  // ceiling (the blocks' fronts) are not left in flat ambient.
  scene.lights = {PointLight{{0.0f, 1.85f, 0.1f}, glm::vec3(0.85f)},
                  PointLight{{0.9f, 1.5f, 3.0f}, glm::vec3(0.35f)}};
  scene.camera = Camera{{0.0f, 1.0f, 3.5f}, {0.0f, 0.9f, 0.0f}, {0.0f, 1.0f, 0.0f}, 40.0f};
  scene.validate();
  return scene;
}

}  // namespace octrace
