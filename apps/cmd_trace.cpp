#include <cstdio>
#include <memory>

#include "cli_commands.h"
#include "cli_common.h"
#include "octrace/image_io.h"

namespace octrace::cli {

namespace {
struct TraceArgs {
  SceneOptions scene;
  std::string rays, hits;
};

int run_trace(const TraceArgs& a) {
  const std::vector<OctRay> rays = read_rays(a.rays);
  const Scene scene = load_scene_with_progress(a.scene);
  auto backend = create_backend(a.scene.backend, backend_options(a.scene));
  const PreparedRun run = prepare_run(scene, pipeline_options(a.scene, scene));
  auto ds = backend->upload(run.prepared);
  std::vector<OctHit> hits;
  backend->trace(*ds, rays, hits);
  write_hits(a.hits, hits, static_cast<std::uint32_t>(hits.size()), 1);
  std::size_t hit_count = 0;
  for (const auto& h : hits) hit_count += h.prim >= 0;
  std::printf("%zu rays, %zu hits, wrote %s\n", rays.size(), hit_count, a.hits.c_str());
  return 0;
}
}  // namespace

std::function<int()> register_trace(CLI::App& app) {
  auto args = std::make_shared<TraceArgs>();
  CLI::App* sub = app.add_subcommand("trace", "trace a rays file and write the closest hits");
  add_scene_options(*sub, args->scene, true);
  sub->get_option("SCENE")->required();
  sub->add_option("--rays", args->rays, "rays file (docs/file-formats.md)")->required();
  sub->add_option("--hits", args->hits, "hits file to write")->required();
  return [sub, args]() { return sub->parsed() ? run_trace(*args) : -1; };
}

}  // namespace octrace::cli
