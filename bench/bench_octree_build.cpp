// Octree build-time benchmark: the canonical build (core/src/octree_build.cpp) of each scene,
// serial and parallel, timed over --repeats builds after one warm-up, reported as median, min and
// max. Both modes are measured in this same run, alternating, and the parallel tree is checked to
// be the serial one before anything is timed.
#include <fmt/format.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "bench_main.h"
#include "octrace/octree.h"
#include "octrace/octree_layout.h"
#include "octrace/pipeline.h"
#include "octrace/prepared_scene.h"
#include "octrace/scenes.h"

namespace octrace {
namespace {

OctreeBuildOptions in_mode(OctreeBuildMode mode) {
  OctreeBuildOptions o;
  o.mode = mode;
  return o;
}

double cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

// One timed build: wall-clock milliseconds and the process's CPU milliseconds over it (all
// threads, kernel time included).
std::pair<double, double> build_ms(const Scene& s, const OctreeParams& p, OctreeBuildMode mode) {
  const double c0 = cpu_ms();
  const auto t0 = std::chrono::steady_clock::now();
  const CanonicalOctree t = build_octree(s, p, in_mode(mode));
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  const double cpu = cpu_ms() - c0;
  if (t.nodes.empty()) throw Error("octree build produced no nodes");
  return {ms, cpu};
}

bool same_tree(const CanonicalOctree& a, const CanonicalOctree& b) {
  if (a.nodes.size() != b.nodes.size() || a.leaf_prims != b.leaf_prims) return false;
  for (std::size_t i = 0; i < a.nodes.size(); ++i) {
    const OctreeNode &x = a.nodes[i], &y = b.nodes[i];
    if (x.key != y.key || x.kind != y.kind || x.first_prim != y.first_prim ||
        x.prim_count != y.prim_count || x.centre != y.centre || x.half != y.half ||
        !std::equal(x.children, x.children + 8, y.children))
      return false;
  }
  return true;
}

// How many cores the machine gives this process right now: a fixed amount of independent work
// spread over TBB's threads, its process CPU time divided by its wall time. On a machine shared
// with other jobs this is what bounds the parallel build's speed-up, so the table reports it.
double measured_parallelism() {
  const double c0 = cpu_ms();
  const auto t0 = std::chrono::steady_clock::now();
  std::atomic<double> sink{0.0};
  tbb::parallel_for(0, 64, [&](int i) {
    double s = 0.0;
    for (int k = 0; k < 400000; ++k) s += std::sqrt(static_cast<double>(k + i));
    if (s < 0.0) sink = s;
  });
  const double wall =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return (cpu_ms() - c0) / wall;
}

struct Summary {
  double min = 0, median = 0, max = 0;
};

Summary summarize(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return Summary{v.front(), n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]), v.back()};
}

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// What bench_peer counts as octrace's build (prepare_run: the octree build, the layout packing and
// the device buffers), timed phase by phase over `repeats` rounds after one warm-up, with
// prepare_run itself timed in the same rounds. Phases: build_octree (default mode, as prepare_run
// uses it), pack_layout, for the sparse layout build_sparse_layout (the two in one pass, which
// prepare_run takes), and prepare_scene.
void pipeline_table(const std::vector<std::string>& scenes, const std::vector<int>& depths,
                    int max_prims, int repeats, Layout layout) {
  std::printf(
      "\n| scene | depth | layout | build_octree ms | pack_layout ms | build_sparse_layout ms | "
      "prepare_scene ms | prepare_run ms (min..max) |\n|---|---:|---|---:|---:|---:|---:|---:|\n");
  for (const std::string& spec : scenes) {
    const Scene scene = load_scene(spec);
    for (int depth : depths) {
      PipelineOptions opts;
      opts.layout = layout;
      opts.octree = OctreeParams{depth, max_prims};
      std::vector<double> tb, tl, tf, tp, tr;
      for (int i = 0; i <= repeats; ++i) {
        // Each way in its own scope, so that each starts with the memory of the one before freed.
        double b = 0.0, l = 0.0, f = 0.0, q = 0.0, r = 0.0;
        {
          auto t0 = std::chrono::steady_clock::now();
          const CanonicalOctree tree = build_octree(scene, opts.octree);
          b = ms_since(t0);
          t0 = std::chrono::steady_clock::now();
          PackedLayout packed = pack_layout(tree, layout, opts.limits);
          l = ms_since(t0);
          t0 = std::chrono::steady_clock::now();
          const PreparedScene prepared = prepare_scene(scene, std::move(packed), scene.features());
          q = ms_since(t0);
        }
        if (layout == Layout::Sparse) {
          const auto t0 = std::chrono::steady_clock::now();
          const PackedLayout packed = build_sparse_layout(scene, opts.octree, opts.limits);
          f = ms_since(t0);
        }
        r = prepare_run(scene, opts).build_ms;
        if (i == 0) continue;  // warm-up
        tb.push_back(b);
        tl.push_back(l);
        tf.push_back(f);
        tp.push_back(q);
        tr.push_back(r);
      }
      const Summary b = summarize(tb), l = summarize(tl), f = summarize(tf), q = summarize(tp),
                    r = summarize(tr);
      std::printf("| %s | %d | %s | %.2f | %.2f | %.2f | %.2f | %.2f (%.2f..%.2f) |\n",
                  spec.c_str(), depth, layout_name(layout), b.median, l.median, f.median, q.median,
                  r.median, r.min, r.max);
      std::fflush(stdout);
    }
  }
}

int run(int argc, char** argv) {
  CLI::App app{"octrace octree build-time benchmark"};
  std::vector<std::string> scenes;
  std::vector<int> depths{7};
  int max_prims = 12, repeats = 5;
  std::size_t threads = 0;
  app.add_option("--scenes", scenes, "scene specs")->delimiter(',')->required();
  app.add_option("--max-depth", depths, "one or more depth limits")->delimiter(',');
  app.add_option("--max-prims-per-leaf", max_prims);
  app.add_option("--repeats", repeats, "timed builds per configuration (after one warm-up)");
  app.add_option("--threads", threads, "TBB parallelism for the parallel build (0: all cores)");
  std::string pipeline;
  app.add_option(
      "--pipeline", pipeline,
      "also time prepare_run's phases with this layout (what bench_peer's build counts)");
  bool only_pipeline = false;
  app.add_flag("--pipeline-only", only_pipeline, "skip the serial/parallel build table");
  CLI11_PARSE(app, argc, argv);
  const bool with_pipeline = !pipeline.empty();
  const Layout pipeline_layout = with_pipeline ? parse_layout(pipeline) : Layout::Sparse;
  if (only_pipeline && !with_pipeline)
    throw OptionError("--pipeline-only", "needs --pipeline LAYOUT");
  if (repeats < 1) throw OptionError("--repeats", "must be at least 1");
  std::unique_ptr<tbb::global_control> limit;
  if (threads > 0)
    limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                  threads);
  const std::size_t used =
      tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism);
  std::printf("TBB threads %zu; measured parallelism %.2f cores\n\n", used, measured_parallelism());
  if (only_pipeline) {
    pipeline_table(scenes, depths, max_prims, repeats, pipeline_layout);
    return 0;
  }
  std::printf(
      "| scene | primitives | depth | per leaf | nodes | refs | serial ms (min..max) | serial CPU "
      "ms | parallel ms, %zu threads (min..max) | serial / parallel |\n",
      used);
  std::printf("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  for (const std::string& spec : scenes) {
    const Scene scene = load_scene(spec);
    for (int depth : depths) {
      const OctreeParams p{depth, max_prims};
      const CanonicalOctree serial = build_octree(scene, p, in_mode(OctreeBuildMode::Serial));
      const CanonicalOctree parallel = build_octree(scene, p, in_mode(OctreeBuildMode::Parallel));
      if (!same_tree(serial, parallel))
        throw Error(fmt::format("{}: the parallel tree differs from the serial one", spec));
      std::vector<double> ts, tp, cs;
      for (int i = 0; i < repeats; ++i) {
        const auto [wall, cpu] = build_ms(scene, p, OctreeBuildMode::Serial);
        ts.push_back(wall);
        cs.push_back(cpu);
        tp.push_back(build_ms(scene, p, OctreeBuildMode::Parallel).first);
      }
      const Summary s = summarize(ts), q = summarize(tp), c = summarize(cs);
      std::printf(
          "| %s | %zu | %d | %d | %zu | %zu | %.1f (%.1f..%.1f) | %.1f | %.1f (%.1f..%.1f) | "
          "%.2f |\n",
          spec.c_str(), scene.prim_count(), depth, max_prims, serial.nodes.size(),
          serial.leaf_prims.size(), s.median, s.min, s.max, c.median, q.median, q.min, q.max,
          s.median / q.median);
      std::fflush(stdout);
    }
  }
  if (with_pipeline) pipeline_table(scenes, depths, max_prims, repeats, pipeline_layout);
  return 0;
}

}  // namespace
}  // namespace octrace

int main(int argc, char** argv) {
  return octrace::bench::guarded_main("bench_octree_build", octrace::run, argc, argv);
}
