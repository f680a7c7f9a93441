// `octrace check`: renders one scene on every usable backend and layout and compares each with
// the double-precision reference and with TBB. Tolerances are in docs/cross-checks.md.
#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>

#include "api_detail.h"
#include "cli_commands.h"
#include "cli_common.h"
#include "octrace/error.h"
#include "octrace/file_io.h"
#include "octrace/frame_timing.h"
#include "octrace/image_io.h"
#include "octrace/reference.h"
#include "progress.h"

namespace octrace::cli {

namespace {

struct CheckArgs {
  SceneOptions scene;
  ViewOptions view;
  int frames = 3;
  double max_tie_fraction = 1e-3;
  double min_psnr = 40.0;
  bool layout_given = false;
};

struct Row {
  std::string backend, layout, traversal;
  std::size_t mismatches = 0, cracks = 0, ties = 0;  // mismatches other than cracks
  double max_rel_t = 0.0, psnr = INFINITY, median_ms = 0.0;
  bool ok = true;
};

int run_check(CheckArgs a) {
  if (a.frames < 1) throw OptionError("--frames", "must be at least 1");
  apply_memory_budget(a.scene);
  // --layout given: that layout only (an unknown name is an error); otherwise every layout.
  std::vector<Layout> layouts = all_layouts();
  if (a.layout_given) layouts = {parse_layout(a.scene.layout)};
  const BackendOptions bopts = backend_options(a.scene);
  std::vector<BackendStatus> statuses = backend_statuses(bopts);
  // A --device that no backend can take would otherwise check TBB alone and pass.
  if (!a.scene.device.empty() &&
      std::none_of(statuses.begin(), statuses.end(),
                   [](const BackendStatus& s) { return s.usable && s.name != "tbb"; })) {
    std::string why;
    for (const auto& s : statuses)
      if (s.name != "tbb") why += fmt::format("; {}: {}", s.name, s.detail);
    throw OptionError("--device",
                      fmt::format("'{}' selects no usable device{}", a.scene.device, why));
  }
  // Per pixel: the ray, the reference hit, the verdict, the image of the row being checked and
  // the TBB image of each layout.
  require_image_memory(a.view, sizeof(OctRay) + sizeof(RefHit) + sizeof(HitJudgement) +
                                   sizeof(OctPixel) * (1 + layouts.size()));
  const api::Scene loaded = load_scene_with_progress(a.scene);
  const Scene& scene = loaded.data().scene;
  const FrameParams frame = make_view_frame(scene, a.view);
  const std::vector<OctRay> rays = camera_rays(frame);

  const ReferenceTracer ref(scene);
  std::vector<RefHit> exact(rays.size());
  {
    Progress p("reference");
    tbb::parallel_for(std::size_t{0}, rays.size(),
                      [&](std::size_t i) { exact[i] = ref.closest(rays[i]); });
  }

  // One build per layout, shared by every backend.
  std::map<Layout, PreparedRun> runs;
  for (Layout layout : layouts) {
    SceneOptions so = a.scene;
    so.layout = layout_name(layout);
    runs[layout] = prepare_run(scene, pipeline_options(so, scene));
  }

  std::vector<Row> rows;
  std::map<std::string, std::vector<OctPixel>> tbb_images;  // by layout
  // TBB first: it is the image baseline of every other row.
  std::stable_partition(statuses.begin(), statuses.end(),
                        [](const BackendStatus& s) { return s.name == "tbb"; });
  for (const auto& status : statuses) {
    if (!status.usable) {
      std::printf("skipping %s: %s\n", status.name.c_str(), status.detail.c_str());
      continue;
    }
    auto backend = create_backend(status.name, bopts);
    for (Layout layout : layouts) {
      auto ds = backend->upload(runs.at(layout).prepared);
      std::vector<OctPixel> pixels;
      backend->render(*ds, frame, pixels);  // warm-up
      const FrameTimes times = time_frames(*backend, *ds, frame, a.frames, pixels);
      Row r;
      r.backend = backend->name();
      r.layout = layout_name(layout);
      r.traversal = a.scene.traversal;
      r.median_ms = summarize_times(times.frame_ms).median;
      std::vector<HitJudgement> verdicts(rays.size());
      tbb::parallel_for(std::size_t{0}, rays.size(), [&](std::size_t i) {
        verdicts[i] = judge_hit_detail(ref, rays[i], pixels[i].hit, exact[i]);
      });
      for (std::size_t i = 0; i < rays.size(); ++i) {
        const HitVerdict v = verdicts[i].verdict;
        if (v == HitVerdict::Mismatch) ++(verdicts[i].crack ? r.cracks : r.mismatches);
        if (v == HitVerdict::Tie) ++r.ties;
        if (v == HitVerdict::Match && exact[i].prim >= 0)
          r.max_rel_t = std::max(r.max_rel_t, std::fabs(pixels[i].hit.t - exact[i].t) / exact[i].t);
      }
      if (r.backend == "tbb") tbb_images[r.layout] = pixels;
      auto it = tbb_images.find(r.layout);
      if (it == tbb_images.end()) throw Error("check: the TBB baseline image is missing");
      r.psnr = image_psnr(pixels, it->second);
      r.ok = r.mismatches == 0 && r.cracks == 0 &&
             static_cast<double>(r.ties) <= a.max_tie_fraction * rays.size() &&
             r.max_rel_t <= HitTolerance{}.t_rel && r.psnr >= a.min_psnr;
      rows.push_back(r);
    }
  }

  std::printf("\n%s, %ux%u, %zu primitives, %zu rays\n", scene.source.c_str(), a.view.width,
              a.view.height, scene.prim_count(), rays.size());
  std::printf(
      "| backend | layout | traversal | mismatches | cracks | ties | max rel t error | PSNR vs TBB "
      "(dB) | median frame (ms) | ok |\n");
  std::printf("|---|---|---|---:|---:|---:|---|---|---|---|\n");
  bool all_ok = true;
  for (const auto& r : rows) {
    all_ok = all_ok && r.ok;
    std::printf("| %s | %s | %s | %zu | %zu | %zu | %.3g | %s | %.2f | %s |\n", r.backend.c_str(),
                r.layout.c_str(), r.traversal.c_str(), r.mismatches, r.cracks, r.ties, r.max_rel_t,
                std::isinf(r.psnr) ? "inf" : fmt::format("{:.1f}", r.psnr).c_str(), r.median_ms,
                r.ok ? "yes" : "NO");
  }
  std::printf(
      "\ntolerances: 0 mismatches, 0 cracks (misses or leaks through a closed edge or vertex), "
      "ties <= %.3g of rays, max rel t error <= %.0e, PSNR >= %.0f dB\n",
      a.max_tie_fraction, HitTolerance{}.t_rel, a.min_psnr);
  return all_ok ? 0 : 1;
}

}  // namespace

std::function<int()> register_check(CLI::App& app) {
  auto args = std::make_shared<CheckArgs>();
  args->view.width = 128;
  args->view.height = 128;
  CLI::App* sub = app.add_subcommand(
      "check", "cross-check every usable backend and layout against the reference");
  add_scene_options(*sub, args->scene, false);
  sub->add_option("--device", args->scene.device, "OpenCL/CUDA device: index or name substring");
  add_view_options(*sub, args->view);
  sub->add_option("--frames", args->frames, "timed frames per row")->capture_default_str();
  return [sub, args]() {
    if (!sub->parsed()) return -1;
    args->layout_given = sub->get_option("--layout")->count() > 0;
    return run_check(*args);
  };
}

}  // namespace octrace::cli
