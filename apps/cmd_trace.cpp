#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <memory>

#include "cli_commands.h"
#include "cli_common.h"
#include "octrace/file_io.h"
#include "octrace/image_io.h"
#include "output_files.h"

namespace octrace::cli {

namespace {
struct TraceArgs {
  SceneOptions scene;
  std::string rays, hits;
};

int run_trace(const TraceArgs& a) {
  apply_memory_budget(a.scene);
  OutputFiles outputs;
  outputs.add("--hits", a.hits);
  std::vector<std::string> inputs = scene_input_paths(a.scene);
  inputs.push_back(a.rays);
  outputs.check_not_inputs(inputs);
  const std::vector<OctRay> rays = read_rays(a.rays);
  // The rays as the library's floats and the library's copy, the hits in both forms, and the
  // hits file's copy of them.
  require_memory(fmt::format("the hits of {} rays", rays.size()),
                 rays.size() * (2 * sizeof(OctRay) + 3 * sizeof(OctHit) + 8));
  const api::Scene scene = load_scene_with_progress(a.scene);
  outputs.check_not_inputs(scene.input_files());
  api::Renderer renderer(scene, to_settings(a.scene));
  std::vector<api::Hit> api_hits(rays.size());
  std::vector<float> values(rays.size() * 8);
  for (std::size_t i = 0; i < rays.size(); ++i) {
    const OctRay& r = rays[i];
    const float v[8] = {r.org_tmin.x, r.org_tmin.y, r.org_tmin.z, r.dir_tmax.x,
                        r.dir_tmax.y, r.dir_tmax.z, r.org_tmin.w, r.dir_tmax.w};
    std::copy(v, v + 8, values.begin() + 8 * static_cast<std::ptrdiff_t>(i));
  }
  renderer.trace(values.data(), rays.size(), api_hits.data());
  std::vector<OctHit> hits(rays.size());
  for (std::size_t i = 0; i < rays.size(); ++i)
    hits[i] = OctHit{api_hits[i].prim, api_hits[i].t, api_hits[i].nodes_visited, api_hits[i].flags};
  outputs.stage("--hits", encode_hits(a.hits, hits, static_cast<std::uint32_t>(hits.size()), 1));
  outputs.commit();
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
