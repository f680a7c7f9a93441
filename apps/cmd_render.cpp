#include <fmt/format.h>
#include <tbb/global_control.h>

#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>

#include "api_detail.h"
#include "cli_commands.h"
#include "cli_common.h"
#include "distributed/job.h"
#include "octrace/error.h"
#include "octrace/image_io.h"
#include "output_files.h"
#include "progress.h"
#include "render_command.h"

namespace octrace::cli {

namespace {

int run_render(const RenderArgs& a) {
  // Every TBB loop of this process (the build and the TBB backend): one rank per core, for
  // example, gives each rank one thread.
  std::optional<tbb::global_control> threads;
  if (a.threads && *a.threads > 0)
    threads.emplace(tbb::global_control::max_allowed_parallelism, *a.threads);
  // Under mpirun (even with one rank) the ranks split the work; a camera path is a sequence,
  // split the same way over however many ranks there are (one without mpirun). Otherwise nothing
  // here involves MPI.
  const std::unique_ptr<dist::Job> job = dist::Job::start();
  if (dist::launched_by_mpi() || !a.frames_from.empty()) return run_render_distributed(a, *job);
  if (a.band_rows)
    throw OptionError("--band-rows", "splits the work of ranks under mpirun or of --frames-from");
  if (a.dedicated_coordinator)
    throw OptionError("--dedicated-coordinator", "needs ranks: run it under mpirun");
  if (a.frames && *a.frames < 1)
    throw OptionError("--frames", fmt::format("{} is not a positive count", *a.frames));
  apply_memory_budget(a.scene);
  // Every output is checked before any work, against the others and the inputs named here, and
  // again against the files the scene turns out to read (the meshes and MTL files of a JSON
  // scene) once it is loaded, before anything is rendered.
  OutputFiles outputs;
  outputs.add("-o", a.output);
  if (!a.stats_json.empty()) outputs.add("--stats-json", a.stats_json);
  if (!a.hits.empty()) outputs.add("--hits", a.hits);
  outputs.check_not_inputs(scene_input_paths(a.scene));
  // The pixels, the PNG being encoded (3 bytes a pixel at most) and the hits file's copy.
  require_image_memory(a.view, sizeof(OctPixel) + 3 + (a.hits.empty() ? 0 : 2 * sizeof(OctHit)));
  const api::Scene scene = load_scene_with_progress(a.scene);
  outputs.check_not_inputs(scene.input_files());
  const api::Settings settings = to_settings(a.scene);
  const api::View view = to_view(a.view);
  // The settings and the view are checked before the backend is created, so that a mistake in
  // them is reported even where the backend is unavailable.
  (void)api::detail::pipeline_options(settings, scene.data().scene);
  api::check_view(scene, view);
  std::optional<api::Renderer> renderer;
  {
    Progress p("building octree");
    renderer.emplace(scene, settings);
  }
  const int frames = a.frames.value_or(1);
  const std::vector<OctPixel>* pixels = nullptr;
  {
    Progress p("rendering", static_cast<std::size_t>(frames));
    pixels = &api::detail::render_pixels(renderer->data(), view, frames, a.frames.has_value(),
                                         [&](int i) { p.update(static_cast<std::size_t>(i + 1)); });
  }
  if (const std::uint64_t overflows = renderer->queue_overflows())
    std::fprintf(stderr,
                 "warning: %llu rays overflowed the bfs queue; their hits may be incomplete\n",
                 static_cast<unsigned long long>(overflows));

  outputs.stage("-o", encode_png(a.output, *pixels, a.view.width, a.view.height));
  if (!a.hits.empty()) {
    std::vector<OctHit> hits(pixels->size());
    for (std::size_t i = 0; i < pixels->size(); ++i) hits[i] = (*pixels)[i].hit;
    outputs.stage("--hits", encode_hits(a.hits, hits, a.view.width, a.view.height));
  }
  const nlohmann::json& j = renderer->data().stats;
  if (!a.stats_json.empty()) outputs.stage("--stats-json", renderer->stats_json());
  outputs.commit();
  std::printf("%s: %ux%u, %s/%s/%s, %zu primitives, build %.1f ms, upload %.1f ms\n",
              scene.data().scene.source.c_str(), a.view.width, a.view.height,
              renderer->backend().c_str(), renderer->layout().c_str(),
              renderer->traversal().c_str(), scene.primitive_count(), j["build_ms"].get<double>(),
              j["upload_ms"].get<double>());
  std::printf("frame ms over %d frame%s: min %.2f, median %.2f, max %.2f; %.2f Mrays/s; wrote %s\n",
              frames, frames == 1 ? "" : "s", j["frame_ms"]["min"].get<double>(),
              j["frame_ms"]["median"].get<double>(), j["frame_ms"]["max"].get<double>(),
              j["mrays"].get<double>(), a.output.c_str());
  return 0;
}

}  // namespace

std::function<int()> register_render(CLI::App& app) {
  auto args = std::make_shared<RenderArgs>();
  CLI::App* sub = app.add_subcommand("render", "render a scene to a PNG");
  add_scene_options(*sub, args->scene, true);
  add_view_options(*sub, args->view);
  sub->add_option("-o,--output", args->output, "output PNG")->capture_default_str();
  sub->add_option("--frames", args->frames, "render N timed frames after one warm-up");
  sub->add_option("--stats-json", args->stats_json, "write timings and counters as JSON");
  sub->add_option("--hits", args->hits, "write per-pixel closest hits (docs/file-formats.md)");
  sub->add_option("--frames-from", args->frames_from,
                  "render the cameras of a camera path (JSON) as an image sequence; -o (and "
                  "--hits) then need %d or %0Nd for the frame number (docs/distributed.md)")
      ->excludes("--frames");
  sub->add_option("--band-rows", args->band_rows,
                  "rows per band when ranks under mpirun or --frames-from split the work "
                  "(default: about 16 bands per rank, at least 8 rows)");
  sub->add_flag("--dedicated-coordinator", args->dedicated_coordinator,
                "under mpirun, rank 0 only hands out and gathers bands and renders none (for jobs "
                "of many ranks, where answering between its own bands delays the others)");
  sub->add_option("--threads", args->threads,
                  "TBB threads of this process, for the octree build and the tbb backend (0, the "
                  "default: all the hardware threads)");
  return [sub, args]() { return sub->parsed() ? run_render(*args) : -1; };
}

}  // namespace octrace::cli
