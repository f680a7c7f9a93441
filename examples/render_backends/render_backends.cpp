// Renders a scene on every backend this octrace can run here and compares each image with the
// TBB backend's: the fraction of pixels whose primary hit is another primitive, and the largest
// colour difference. Usage: render_backends [SCENE] [SIZE]; exits 1 if a backend disagrees.
#include <octrace/octrace.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace {
octrace::api::Image render_on(const octrace::api::Scene& scene, const std::string& backend,
                              const octrace::api::View& view) {
  octrace::api::Settings settings;
  settings.backend = backend;
  octrace::api::Renderer renderer(scene, settings);
  octrace::api::Image img = renderer.render(view);
  std::printf("%-7s %s: %ux%u\n", backend.c_str(), renderer.device().c_str(), img.width,
              img.height);
  return img;
}
}  // namespace

int main(int argc, char** argv) try {
  const std::string spec = argc > 1 ? argv[1] : "builtin:room";
  const unsigned size = argc > 2 ? static_cast<unsigned>(std::stoul(argv[2])) : 64;
  const octrace::api::Scene scene = octrace::api::Scene::load(spec);
  octrace::api::View view;
  view.width = view.height = size;

  // TBB is the reference backend; every other usable one is compared with it.
  const octrace::api::Image tbb = render_on(scene, "tbb", view);
  bool ok = true;
  for (const octrace::api::BackendInfo& b : octrace::api::backends()) {
    if (b.name == "tbb") continue;
    if (!b.usable) {
      std::printf("%-7s skipped: %s\n", b.name.c_str(), b.detail.c_str());
      continue;
    }
    const octrace::api::Image img = render_on(scene, b.name, view);
    std::size_t other_prim = 0;
    float max_diff = 0.0f;
    for (std::size_t i = 0; i < img.hits.size(); ++i)
      other_prim += img.hits[i].prim != tbb.hits[i].prim;
    for (std::size_t i = 0; i < img.rgb.size(); ++i)
      max_diff = std::max(max_diff, std::fabs(img.rgb[i] - tbb.rgb[i]));
    const double frac = static_cast<double>(other_prim) / img.hits.size();
    std::printf("        vs tbb: %.3f%% of pixels hit another primitive, max colour diff %.3g\n",
                100.0 * frac, max_diff);
    ok = ok && frac <= 1e-3;  // ties along shared edges only (docs/cross-checks.md)
  }
  return ok ? 0 : 1;
} catch (const octrace::Error& e) {
  std::fprintf(stderr, "render_backends: error: %s\n", e.what());
  return 2;
}
