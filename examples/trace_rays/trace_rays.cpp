// Traces rays of one's own against the unit icosphere builtin:sphere:3 (radius 1 at the origin):
// a fan of rays from z = -5 towards the sphere, and one pointing away. Each ray aimed at the
// centre must hit at t between 5 - 1 and 5 - r_in, r_in the radius of the faces' inscribed
// sphere (above 0.99 at 3 subdivisions); the ray pointing away must miss. Exits 1 otherwise.
#include <octrace/octrace.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

int main(int argc, char** argv) try {
  octrace::api::Settings settings;
  if (argc > 1) settings.backend = argv[1];
  const octrace::api::Scene scene = octrace::api::Scene::load("builtin:sphere:3");
  octrace::api::Renderer renderer(scene, settings);

  const float inf = std::numeric_limits<float>::infinity();
  std::vector<octrace::api::Ray> rays;
  for (int i = -2; i <= 2; ++i)  // aimed at the centre from points on a line at z = -5
    for (int j = -2; j <= 2; ++j) {
      const float ox = 0.3f * i, oy = 0.3f * j, oz = -5.0f;
      const float len = std::sqrt(ox * ox + oy * oy + oz * oz);
      rays.push_back({{ox, oy, oz}, {-ox / len, -oy / len, -oz / len}, 0.0f, inf});
    }
  rays.push_back({{0.0f, 0.0f, -5.0f}, {0.0f, 0.0f, -1.0f}, 0.0f, inf});  // away: a miss

  const std::vector<octrace::api::Hit> hits = renderer.trace(rays);
  bool ok = true;
  for (std::size_t k = 0; k < rays.size(); ++k) {
    const auto& o = rays[k].origin;
    const float dist = std::sqrt(o[0] * o[0] + o[1] * o[1] + o[2] * o[2]);
    const bool away = k + 1 == rays.size();
    const bool good =
        away ? hits[k].prim < 0
             : hits[k].prim >= 0 && hits[k].t >= dist - 1.0f - 1e-5f && hits[k].t <= dist - 0.99f;
    std::printf("ray %2zu: prim %5d t %-10g %s\n", k, hits[k].prim, hits[k].t,
                good ? "ok" : "WRONG");
    ok = ok && good;
  }
  std::printf("%zu rays on %s (%s/%s)\n", rays.size(), renderer.backend().c_str(),
              renderer.layout().c_str(), renderer.traversal().c_str());
  return ok ? 0 : 1;
} catch (const octrace::Error& e) {
  std::fprintf(stderr, "trace_rays: error: %s\n", e.what());
  return 2;
}
