// Frame-time benchmark over scenes x backends x layout:traversal configurations. Every
// configuration is validated against the double-precision reference on a sample of its primary
// rays before it is timed; each is warmed up, timed over --frames frames, and reported as median,
// min and max, with the traversal's work per primary ray (node box tests, primitive tests) and the
// layout's bytes and build time. Ratios compare configurations measured in this same run: against
// the first backend (same scene and configuration), against the first configuration (same scene
// and backend; by default the thesis's hash:bfs) and against the exhaustive layout. --quick runs a
// small version in seconds, as the test suite does, so that the benchmark cannot rot.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "bench_main.h"
#include "bench_validate.h"
#include "octrace/error.h"
#include "octrace/frame_timing.h"
#include "octrace/image_io.h"
#include "octrace/pipeline.h"
#include "octrace/reference.h"
#include "octrace/registry.h"
#include "octrace/scenes.h"

namespace octrace {
namespace {

struct Row {
  std::string scene, backend, layout;  // layout is "layout:traversal"
  std::size_t prims = 0;
  double build_ms = 0, min = 0, median = 0, max = 0;
  double nodes_per_ray = 0, prims_per_ray = 0;
  std::uint64_t layout_bytes = 0;
  std::size_t validated = 0, ties = 0;
};

int run(int argc, char** argv) {
  CLI::App app{"octrace frame-time benchmark"};
  std::vector<std::string> scenes{"builtin:points:16000"}, backends{"tbb"};
  std::vector<std::string> layouts{"hash:bfs",     "linear:bfs",     "linear:ordered",
                                   "hash:ordered", "sparse:ordered", "exhaustive:bfs"};
  bool quick = false;
  unsigned width = 512, height = 512;
  int frames = 10, max_depth = 7, max_prims = 8, points_max_prims = 1;
  std::size_t validate_rays = 2048;
  std::string csv_path, md_path;
  double max_layout_mb = 4096;
  std::size_t exhaustive_max_prims = 0;
  app.add_option("--scenes", scenes, "scene specs")->delimiter(',');
  app.add_option("--backends", backends, "backends; the first is the ratio baseline")
      ->delimiter(',');
  app.add_option("--layouts", layouts,
                 "layout:traversal configurations (a bare layout means its ordered traversal, or "
                 "bfs for exhaustive); the first is the ratio baseline")
      ->delimiter(',');
  app.add_flag("--quick", quick,
               "a seconds-long run for the test suite: 64x64, 2 frames, two small built-in scenes");
  app.add_option("--width", width);
  app.add_option("--height", height);
  app.add_option("--frames", frames, "timed frames per configuration");
  app.add_option("--max-depth", max_depth);
  app.add_option("--max-prims-per-leaf", max_prims, "for meshes");
  app.add_option("--points-max-prims-per-leaf", points_max_prims,
                 "for point clouds (the thesis used 1)");
  app.add_option("--max-layout-mb", max_layout_mb);
  app.add_option("--exhaustive-max-prims", exhaustive_max_prims,
                 "skip the exhaustive layout above this many primitives (0: never skip)");
  app.add_option("--validate-rays", validate_rays,
                 "primary rays checked against the reference first");
  app.add_option("--csv", csv_path, "CSV output");
  app.add_option("--md", md_path, "Markdown table output");
  CLI11_PARSE(app, argc, argv);
  if (quick) {
    scenes = {"builtin:points:1000", "builtin:sphere:2"};
    width = height = 64;
    frames = 2;
    validate_rays = 512;
  }
  if (frames < 1) throw OptionError("--frames", "must be at least 1");
  struct Config {
    std::string name;
    Layout layout;
    Traversal traversal;
  };
  std::vector<Config> configs;
  for (const auto& c : layouts) {
    const auto colon = c.find(':');
    const Layout l = parse_layout(c.substr(0, colon));
    const Traversal t = colon != std::string::npos ? parse_traversal(c.substr(colon + 1))
                        : l == Layout::Exhaustive  ? Traversal::Bfs
                                                   : Traversal::Ordered;
    if (!traversal_supports(l, t))
      throw OptionError("--layouts", fmt::format("{} cannot be paired with {}", layout_name(l),
                                                 traversal_name(t)));
    configs.push_back(Config{fmt::format("{}:{}", layout_name(l), traversal_name(t)), l, t});
  }
  std::vector<Row> rows;
  for (const auto& spec : scenes) {
    const Scene scene = load_scene(spec);
    const bool points = scene.triangles.empty();
    const Camera cam = scene.camera ? *scene.camera : default_camera_for(scene.bounds());
    const FrameParams frame = make_frame(cam, scene.lights, scene.background, width, height);
    const auto all_rays = camera_rays(frame);
    // An even sample across the image, judged against the brute-force reference.
    const ReferenceTracer ref(scene);
    const bench::ReferenceSample sample = bench::reference_sample(ref, all_rays, validate_rays);

    for (const auto& bname : backends) {
      const std::unique_ptr<Backend> backend = bench::backend_or_skip(bname);
      if (!backend) continue;
      for (const Config& config : configs) {
        const std::string& lname = config.name;
        if (config.layout == Layout::Exhaustive && exhaustive_max_prims > 0 &&
            scene.prim_count() > exhaustive_max_prims) {
          std::fprintf(stderr,
                       "skipping %s exhaustive: %zu primitives > --exhaustive-max-prims %zu\n",
                       spec.c_str(), scene.prim_count(), exhaustive_max_prims);
          continue;
        }
        PipelineOptions o;
        o.layout = config.layout;
        o.traversal = config.traversal;
        o.octree.max_depth = max_depth;
        o.octree.max_prims_per_leaf = points ? points_max_prims : max_prims;
        o.limits.max_bytes = static_cast<std::uint64_t>(max_layout_mb * 1024 * 1024);
        PreparedRun prun;
        try {
          prun = prepare_run(scene, o);
        } catch (const Error& e) {
          std::fprintf(stderr, "skipping %s %s: %s\n", spec.c_str(), lname.c_str(), e.what());
          continue;
        }
        auto ds = backend->upload(prun.prepared);
        std::vector<OctPixel> pixels;
        backend->render(*ds, frame, pixels);  // warm-up, and the image validated below
        Row r{spec, bname, lname, scene.prim_count(), prun.build_ms};
        r.layout_bytes = prun.prepared.layout_stats.bytes;
        const bench::SampleVerdicts v =
            bench::require_sample(fmt::format("{} {} {}", spec, bname, lname), ref, all_rays,
                                  sample, [&](std::size_t i) { return pixels[i].hit; });
        r.ties = v.ties;
        r.validated = v.judged;
        for (const OctPixel& px : pixels) {
          r.nodes_per_ray += px.hit.nodes_visited;
          r.prims_per_ray += px.prims_tested;
        }
        r.nodes_per_ray /= static_cast<double>(std::max<std::size_t>(1, pixels.size()));
        r.prims_per_ray /= static_cast<double>(std::max<std::size_t>(1, pixels.size()));
        const TimeSummary s =
            summarize_times(time_frames(*backend, *ds, frame, frames, pixels).frame_ms);
        r.min = s.min;
        r.max = s.max;
        r.median = s.median;
        std::fprintf(
            stderr,
            "%s %s %s: median %.2f ms (min %.2f, max %.2f), %.1f nodes and %.1f prims per ray, "
            "%zu rays validated, %zu ties\n",
            spec.c_str(), bname.c_str(), lname.c_str(), r.median, r.min, r.max, r.nodes_per_ray,
            r.prims_per_ray, r.validated, r.ties);
        rows.push_back(r);
      }
    }
  }

  auto find = [&](const std::string& sc, const std::string& b, const std::string& l) -> const Row* {
    for (const auto& r : rows)
      if (r.scene == sc && r.backend == b && r.layout == l) return &r;
    return nullptr;
  };
  auto ratio = [](const Row* base, const Row& r) {
    return base && base->median > 0 ? fmt::format("{:.3f}", r.median / base->median)
                                    : std::string("");
  };
  const std::string& base_config = configs.front().name;
  std::string csv =
      "scene,primitives,backend,layout,build_ms,layout_bytes,median_ms,min_ms,max_ms,nodes_per_ray,"
      "prims_per_ray,validated_rays,ties,ratio_vs_" +
      backends.front() + ",ratio_vs_" + base_config + ",ratio_vs_exhaustive\n";
  std::string md = fmt::format(
      "| scene | prims | backend | layout:traversal | median ms | min ms | max ms | nodes/ray | "
      "prims/ray | / {} | / {} | / exhaustive | layout MiB | build ms |\n"
      "|---|---:|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n",
      backends.front(), base_config);
  for (const auto& r : rows) {
    const std::string rb = ratio(find(r.scene, backends.front(), r.layout), r);
    const std::string rc = ratio(find(r.scene, r.backend, base_config), r);
    const std::string re = ratio(find(r.scene, r.backend, "exhaustive:bfs"), r);
    csv += fmt::format("{},{},{},{},{:.3f},{},{:.3f},{:.3f},{:.3f},{:.2f},{:.2f},{},{},{},{},{}\n",
                       r.scene, r.prims, r.backend, r.layout, r.build_ms, r.layout_bytes, r.median,
                       r.min, r.max, r.nodes_per_ray, r.prims_per_ray, r.validated, r.ties, rb, rc,
                       re);
    md += fmt::format(
        "| {} | {} | {} | {} | {:.2f} | {:.2f} | {:.2f} | {:.1f} | {:.1f} | {} | {} | {} | {:.2f} "
        "| "
        "{:.1f} |\n",
        r.scene, r.prims, r.backend, r.layout, r.median, r.min, r.max, r.nodes_per_ray,
        r.prims_per_ray, rb, rc, re, static_cast<double>(r.layout_bytes) / (1024.0 * 1024.0),
        r.build_ms);
  }
  bench::write_tables(csv_path, csv, md_path, md);
  return 0;
}

}  // namespace
}  // namespace octrace

int main(int argc, char** argv) {
  return octrace::bench::guarded_main("bench_frames", octrace::run, argc, argv);
}
