// octrace against a peer, Intel Embree 3 (issue 9): the same scenes, the same primary rays
// (octrace's camera_rays, docs/camera.md), the same threads, timed in the same run.
//
// Per scene, Embree gets the same geometry with the same primitive ids (embree_peer.h), built with
// RTC_SCENE_FLAG_NONE and RTC_BUILD_QUALITY_MEDIUM, and traces each frame two ways: single rays
// (rtcIntersect1) and packets of 8 (rtcIntersect8); with --embree-robust a second Embree scene
// built with RTC_SCENE_FLAG_ROBUST traces them too (rows "Embree robust ..."; the ratios stay
// against the default scene's rows, but for a last column, time / E1 robust). octrace renders each
// --layouts x --traversals pair on each --backends backend. Both see the scene as primary
// visibility (primary_only: no lights, no mirrors or glass), so an octrace frame traces one ray per
// pixel and no shadow, reflection or refraction rays; it still forms its rays, fetches each hit's
// surface and shades it (ambient), which Embree's loop does not (it reads precomputed rays and
// stores id and t). So each octrace configuration gets two rows: "frame" (the full render call, as
// above) and "trace" (the backend's trace call on the same precomputed rays, storing an OctHit per
// ray: the work Embree's loop does, plus octrace's per-ray counters, which every variant keeps).
// The trace call gets the rays in the order Embree's loop takes them, 8x8 pixel tiles
// (embree::tile_order; before 2026-12-24 it got them in row order, 2-3% slower on the meshes,
// docs/benchmarks.md).
//
// Before anything of a scene is timed: Embree's and octrace's hits are judged against the
// double-precision reference on a sample of rays (any octrace mismatch aborts, as in
// bench_frames; Embree is allowed 0.1% of the sample), and octrace's primary hit of every pixel is
// compared with each Embree mode's (hit or miss, primitive id; two different primitives hit at the
// same t within 1e-4 * max(1, t), each confirmed by the reference, are a tie: a shared edge or
// vertex). More than 0.1% of the rays disagreeing beyond ties aborts the run. Then each tracer is
// warmed up and timed over --frames frames; builds are timed over --build-repeats repeats (octrace:
// prepare_run's octree build plus layout packing; Embree: rtcCommitScene).
#include <fmt/format.h>
#include <tbb/global_control.h>
#include <tbb/info.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include "bench_main.h"
#include "bench_validate.h"
#include "embree_peer.h"
#include "octrace/error.h"
#include "octrace/frame_timing.h"
#include "octrace/image_io.h"
#include "octrace/pipeline.h"
#include "octrace/reference.h"
#include "octrace/registry.h"
#include "octrace/scenes.h"

namespace octrace {
namespace {

namespace embree = bench::embree;

constexpr double kTieRelT = 1e-4;              // |t_a - t_b| <= kTieRelT * max(1, t): a tie
constexpr double kMaxDisagreeFraction = 1e-3;  // of a frame's rays, beyond ties

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// ---- comparison --------------------------------------------------------------------------------

// octrace's primary hit of every pixel against Embree's. Equal: both miss, or both hit the same
// primitive at t within the tolerance. Tie: both hit different primitives at t within the
// tolerance, and the reference confirms that the ray meets each of the two at its tracer's t (with
// judge_hit's edge margin): a shared edge or vertex, or coincident surfaces. Anything else is off.
struct Agreement {
  std::size_t rays = 0, ties = 0, off = 0;
  std::string first_off;
};

Agreement compare_hits(const ReferenceTracer& ref, const std::vector<OctRay>& rays,
                       const std::vector<OctPixel>& pixels, const embree::Hits& peer) {
  const double margin = HitTolerance{}.margin;
  Agreement a;
  a.rays = pixels.size();
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    const OctHit& h = pixels[i].hit;
    const std::int32_t p = peer.prim[i];
    const double ta = h.t, tb = peer.t[i];
    const double tol = kTieRelT * std::max(1.0, ta);
    const bool both_hit = h.prim >= 0 && p >= 0;
    const bool close_t = both_hit && std::fabs(ta - tb) <= tol;
    if (h.prim == p && (!both_hit || close_t)) continue;
    if (close_t && std::fabs(ref.prim_hit(rays[i], h.prim, margin) - ta) <= tol &&
        std::fabs(ref.prim_hit(rays[i], p, margin) - tb) <= tol) {
      ++a.ties;
      continue;
    }
    if (a.off++ == 0)
      a.first_off =
          fmt::format("pixel {}: octrace prim {} t {}, Embree prim {} t {}", i, h.prim, ta, p, tb);
  }
  return a;
}

// ---- the benchmark -----------------------------------------------------------------------------

struct Row {
  std::string scene;
  std::size_t prims = 0;
  std::string backend, layout, traversal;  // Embree rows: "embree", "bvh", the call
  TimeSummary frame, build;
  std::uint64_t layout_bytes = 0;
  bench::SampleVerdicts ref;
  Agreement vs1, vs8;  // octrace rows only
  bool is_embree = false;
  std::string mode;  // octrace rows: "frame" (render) or "trace" (trace call on the rays)
  std::string tracer() const {
    return is_embree ? "Embree " + traversal
                     : "octrace " + backend + " " + layout + " " + traversal + " " + mode;
  }
};

// An octrace configuration of one scene: validated first, timed after every validation passed.
// "tbb-rays" and "opencl-rays" in --backends: the TBB or OpenCL backend tracing ray by ray
// (OCTRACE_TBB_PACKETS=off, OCTRACE_OPENCL_PACKETS=off, set around each of its calls), as CUDA
// does, so that a run measures what the packet traversal gains, as ratios of one run.
constexpr const char* kTbbRays = "tbb-rays";
constexpr const char* kOpenclRays = "opencl-rays";

struct LiveBackend {
  std::unique_ptr<Backend> backend;
  std::string name;
  bool rays_only = false;
};

// Sets OCTRACE_TBB_PACKETS=off and OCTRACE_OPENCL_PACKETS=off (each backend reads its own) for
// its lifetime when asked to.
class RaysOnly {
 public:
  explicit RaysOnly(bool on) : on_(on) {
    if (!on_) return;
    setenv("OCTRACE_TBB_PACKETS", "off", 1);
    setenv("OCTRACE_OPENCL_PACKETS", "off", 1);
  }
  ~RaysOnly() {
    if (!on_) return;
    unsetenv("OCTRACE_TBB_PACKETS");
    unsetenv("OCTRACE_OPENCL_PACKETS");
  }
  RaysOnly(const RaysOnly&) = delete;
  RaysOnly& operator=(const RaysOnly&) = delete;

 private:
  bool on_;
};

// One Embree tracer of a scene: its scene (default or robust flags) and call.
struct EmbreeTracer {
  RTCScene scene = nullptr;
  embree::Mode mode = embree::Mode::Single;
  embree::Hits hits;
  Row row;
};

struct OctConfig {
  Backend* backend = nullptr;
  bool rays_only = false;
  std::unique_ptr<DeviceScene> ds;
  Row row;
};

// The scene as primary visibility: no lights (so no shadow rays, and ambient shading only) and no
// mirror or glass, so that whichever compiled kernel variant covers it, an octrace frame traces
// exactly one ray per pixel, as Embree's loop does.
Scene primary_only(Scene s) {
  s.lights.clear();
  for (auto& m : s.materials) m.reflectivity = m.transparency = 0.0f;
  return s;
}

std::vector<std::string> default_scenes() {
  std::vector<std::string> out;
  const std::filesystem::path models = OCTRACE_SHARED_MODELS;
  for (const char* name : {"bun_zipper_res4.ply", "bun_zipper.ply", "horse.ply", "teapot.obj",
                           "CornellBox-Original.obj"}) {
    const std::filesystem::path p = models / name;
    if (std::filesystem::exists(p))
      out.push_back(p.string());
    else
      std::fprintf(stderr, "default scene %s not found, left out\n", p.string().c_str());
  }
  out.push_back("builtin:points:16000");
  return out;
}

std::string ratio(double a, double b) { return b > 0 ? fmt::format("{:.3f}", a / b) : ""; }

int run(int argc, char** argv) {
  CLI::App app{"octrace against Intel Embree 3: same scenes, same primary rays, same threads"};
  std::vector<std::string> scenes, backends{"tbb"}, layouts{"linear", "hash", "sparse"},
      traversals{"bfs", "ordered"}, slot_orders{"auto"}, leaf_corners{"on"};
  unsigned width = 512, height = 512;
  int frames = 10, build_repeats = 3, max_depth = 6, max_prims = 12, points_max_prims = 12;
  int threads = 0;
  std::size_t validate_rays = 2048;
  double max_layout_mb = 4096;
  bool quick = false, embree_robust = false;
  std::string timing = "interleaved";
  std::string csv_path, md_path, embree_config;
  app.add_option("--scenes", scenes,
                 "scene specs (default: the shared meshes found, and builtin:points:16000)")
      ->delimiter(',');
  app.add_option(
         "--backends", backends,
         "octrace backends; tbb-rays, opencl-rays: TBB or OpenCL tracing ray by ray, without "
         "their packets")
      ->delimiter(',');
  app.add_option("--layouts", layouts, "octrace layouts")->delimiter(',');
  app.add_option("--traversals", traversals, "octrace traversals")->delimiter(',');
  app.add_option("--slots", slot_orders,
                 "triangle slot orders (core/kernel/base/buffer_list.h, SlotOrder): auto "
                 "(prepare_run's default), morton, id (layout rows named <layout>/morton-slots, "
                 "<layout>/id-slots)")
      ->delimiter(',')
      ->check(CLI::IsMember({"auto", "morton", "id"}));
  app.add_option("--leaf-corners", leaf_corners,
                 "the sparse layout's leaf corners (PipelineOptions::leaf_corners): on (the "
                 "default), off (rows named sparse/no-corners; other layouts have none)")
      ->delimiter(',')
      ->check(CLI::IsMember({"on", "off"}));
  app.add_option("--width", width);
  app.add_option("--height", height);
  app.add_option("--frames", frames, "timed frames per tracer, after one warm-up");
  app.add_option("--build-repeats", build_repeats, "builds timed per configuration (median)");
  app.add_option("--timing", timing,
                 "interleaved: frames of all tracers in rounds (robust to a changing load); "
                 "blocks: each tracer's frames back to back")
      ->check(CLI::IsMember({"interleaved", "blocks"}));
  app.add_option("--threads", threads, "threads for both (0: all hardware threads)");
  app.add_option("--max-depth", max_depth);
  app.add_option("--max-prims-per-leaf", max_prims, "for meshes");
  app.add_option("--points-max-prims-per-leaf", points_max_prims, "for point clouds");
  app.add_option("--max-layout-mb", max_layout_mb);
  app.add_option("--validate-rays", validate_rays, "rays judged against the reference");
  app.add_option("--embree-config", embree_config, "rtcNewDevice configuration string");
  app.add_flag(
      "--embree-robust", embree_robust,
      "also trace with Embree scenes built with RTC_SCENE_FLAG_ROBUST (rows \"Embree "
      "robust rtcIntersect1/8\" and a last column, time / E1 robust; every other ratio stays "
      "against Embree's defaults)");
  app.add_flag("--quick", quick,
               "CI smoke run: 64x64, 1 frame, 1 build, small built-in scenes (options given "
               "explicitly still win)");
  app.add_option("--csv", csv_path, "CSV output");
  app.add_option("--md", md_path, "Markdown output");
  CLI11_PARSE(app, argc, argv);
  if (quick) {
    if (!app.count("--scenes"))
      scenes = {"builtin:points:1000", "builtin:sphere:2", "builtin:default"};
    if (!app.count("--width")) width = 64;
    if (!app.count("--height")) height = 64;
    if (!app.count("--frames")) frames = 1;
    if (!app.count("--build-repeats")) build_repeats = 1;
  }
  if (scenes.empty()) scenes = default_scenes();
  if (frames < 1) throw OptionError("--frames", "must be at least 1");
  if (build_repeats < 1) throw OptionError("--build-repeats", "must be at least 1");
  if (threads < 0) throw OptionError("--threads", "must be 0 (all) or a thread count");
  // Names checked first.
  std::vector<std::tuple<Layout, Traversal, std::string, bool>> configs;
  for (const auto& l : layouts)
    for (const auto& t : traversals)
      for (const auto& so : slot_orders)
        for (const auto& lc : leaf_corners) {
          if (lc == "off" && parse_layout(l) != Layout::Sparse) continue;
          configs.emplace_back(parse_layout(l), parse_traversal(t), so, lc == "on");
        }

  const bool interleaved = timing == "interleaved";
  const int nthreads = threads > 0 ? threads : tbb::info::default_concurrency();
  // Both tracers run their parallel loops (and Embree its builds) on TBB: one limit for both.
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                            static_cast<std::size_t>(nthreads));
  const embree::Device device = embree::make_device(embree_config);
  const std::string version = embree::version(device.get());
  std::vector<LiveBackend> live;
  for (const auto& b : backends) {
    const bool rays_only = b == kTbbRays || b == kOpenclRays;
    if (auto be = bench::backend_or_skip(b == kTbbRays ? "tbb" : (b == kOpenclRays ? "opencl" : b)))
      live.push_back(LiveBackend{std::move(be), b, rays_only});
  }

  std::vector<Row> rows;
  for (const auto& spec : scenes) {
    const Scene scene = primary_only(load_scene(spec));
    const bool points = scene.triangles.empty();
    const FrameParams frame =
        make_frame(*scene.camera, scene.lights, scene.background, width, height);
    const std::vector<OctRay> rays = camera_rays(frame);
    // octrace's trace call takes the rays in Embree's loop order (8x8 tiles): the same rays in the
    // same order. Its hit k is then pixel order[k]'s.
    const std::vector<std::uint32_t> order = embree::tile_order(width, height);
    std::vector<OctRay> tiled_rays(rays.size());
    for (std::size_t k = 0; k < order.size(); ++k) tiled_rays[k] = rays[order[k]];
    const ReferenceTracer ref(scene);
    const bench::ReferenceSample sample = bench::reference_sample(ref, rays, validate_rays);

    // Embree: builds, then one frame of each mode, judged against the reference. Tracers 0 and 1
    // are the default scene's rtcIntersect1 and rtcIntersect8 (octrace is compared with these),
    // 2 and 3 the robust scene's, with --embree-robust.
    const int embree_scenes = embree_robust ? 2 : 1;
    std::vector<embree::SceneHandle> es(embree_scenes);
    std::vector<EmbreeTracer> etr;
    for (int robust = 0; robust < embree_scenes; ++robust) {
      std::vector<double> commits;
      for (int i = 0; i < build_repeats; ++i) {
        double ms = 0;
        es[robust] = embree::make_scene(device.get(), scene, robust != 0, &ms);
        commits.push_back(ms);
      }
      const TimeSummary embree_build = summarize_times(commits);
      for (int m = 0; m < 2; ++m) {
        EmbreeTracer t;
        t.scene = es[robust].get();
        t.mode = m == 0 ? embree::Mode::Single : embree::Mode::Packet8;
        embree::trace_frame(t.scene, t.mode, rays, width, height, scene.triangles.size(), t.hits);
        Row& r = t.row;
        r.scene = spec;
        r.prims = scene.prim_count();
        r.backend = "embree";
        r.layout = robust ? "bvh-robust" : "bvh";
        r.traversal = std::string(robust ? "robust " : "") + embree::mode_name(t.mode);
        r.is_embree = true;
        r.build = embree_build;
        r.ref = bench::judge_sample(ref, rays, sample, [&](std::size_t i) {
          return OctHit{t.hits.prim[i], t.hits.t[i], 0, 0};
        });
        // A peer is allowed the same 0.1% as the comparison below; octrace is allowed none.
        if (static_cast<double>(r.ref.mismatches) >
            kMaxDisagreeFraction * static_cast<double>(r.ref.judged))
          throw Error(
              fmt::format("validation failed: {} Embree {}: {} of {} sampled rays differ "
                          "from the reference (at most {:.1f}% allowed); first: {}",
                          spec, r.traversal, r.ref.mismatches, r.ref.judged,
                          100.0 * kMaxDisagreeFraction, r.ref.first_mismatch));
        etr.push_back(std::move(t));
      }
    }
    const embree::Hits* peer[2] = {&etr[0].hits, &etr[1].hits};

    // octrace: every configuration built, uploaded, rendered once and validated.
    std::vector<OctConfig> octs;
    for (const auto& lb : live)
      for (const auto& [layout, traversal, slots, corners] : configs) {
        Backend* backend = lb.backend.get();
        const RaysOnly rays_only(lb.rays_only);
        OctConfig c;
        c.backend = backend;
        c.rays_only = lb.rays_only;
        c.row.scene = spec;
        c.row.prims = scene.prim_count();
        c.row.backend = lb.name;
        c.row.layout = layout_name(layout) + (slots == "auto" ? "" : "/" + slots + "-slots") +
                       (corners ? "" : "/no-corners");
        c.row.traversal = traversal_name(traversal);
        const std::string what =
            fmt::format("{} octrace {} {} {}", spec, c.row.backend, c.row.layout, c.row.traversal);
        PipelineOptions o;
        o.layout = layout;
        o.traversal = traversal;
        o.slots = slots == "auto" ? SlotOrder::Auto
                                  : (slots == "morton" ? SlotOrder::Morton : SlotOrder::Id);
        // As the library does (Renderer): corners only for a backend that reads them, so that
        // the other backends' builds do not count them.
        o.leaf_corners = corners && backend->reads_leaf_corners();
        o.octree.max_depth = max_depth;
        o.octree.max_prims_per_leaf = points ? points_max_prims : max_prims;
        o.limits.max_bytes = static_cast<std::uint64_t>(max_layout_mb * 1024 * 1024);
        PreparedRun prun;
        std::vector<double> builds;
        try {
          for (int i = 0; i < build_repeats; ++i) {
            prun = prepare_run(scene, o);
            builds.push_back(prun.build_ms);
          }
          c.ds = backend->upload(prun.prepared);
        } catch (const Error& e) {
          std::fprintf(stderr, "skipping %s: %s\n", what.c_str(), e.what());
          continue;
        }
        c.row.build = summarize_times(builds);
        c.row.layout_bytes = prun.prepared.layout_stats.bytes;
        std::vector<OctPixel> pixels;
        backend->render(*c.ds, frame, pixels);
        const RayCounts n = count_rays(pixels);
        if (n.primary != rays.size() || n.total() != n.primary)
          throw Error(
              fmt::format("{}: a frame traced {} primary and {} other rays, expected {} "
                          "primary only",
                          what, n.primary, n.total() - n.primary, rays.size()));
        c.row.ref = bench::require_sample(what, ref, rays, sample,
                                          [&](std::size_t i) { return pixels[i].hit; });
        std::vector<OctHit> traced;
        backend->trace(*c.ds, tiled_rays, traced);
        if (traced.size() != rays.size())
          throw Error(fmt::format("{}: the trace call gave {} hits for {} rays", what,
                                  traced.size(), rays.size()));
        for (std::size_t k = 0; k < order.size(); ++k) {
          const OctHit& h = traced[k];
          const OctHit& want = pixels[order[k]].hit;
          if (h.prim != want.prim || (h.prim >= 0 && h.t != want.t))
            throw Error(
                fmt::format("{}: the trace call's hit of pixel {} (prim {} t {}) is not the "
                            "frame's (prim {} t {})",
                            what, order[k], h.prim, h.t, want.prim, want.t));
        }
        for (int m = 0; m < 2; ++m) {
          const Agreement a = compare_hits(ref, rays, pixels, *peer[m]);
          (m == 0 ? c.row.vs1 : c.row.vs8) = a;
          if (static_cast<double>(a.off) > kMaxDisagreeFraction * static_cast<double>(a.rays))
            throw Error(fmt::format(
                "validation failed: {} against Embree {}: {} of {} rays ({:.3f}%) disagree "
                "beyond ties (at most {:.1f}% allowed); first: {}",
                what, m == 0 ? "rtcIntersect1" : "rtcIntersect8", a.off, a.rays,
                100.0 * static_cast<double>(a.off) / static_cast<double>(a.rays),
                100.0 * kMaxDisagreeFraction, a.first_off));
        }
        std::fprintf(stderr,
                     "%s: validated (reference: %zu rays, %zu ties; against Embree 1/8: %zu/%zu "
                     "ties, %zu/%zu off of %zu)\n",
                     what.c_str(), c.row.ref.judged, c.row.ref.ties, c.row.vs1.ties, c.row.vs8.ties,
                     c.row.vs1.off, c.row.vs8.off, c.row.vs1.rays);
        octs.push_back(std::move(c));
      }

    // Timing, after every validation of the scene passed. Tracer k < E (E = etr.size()) is
    // Embree's etr[k], the rest are octrace's configurations, each twice: E + 2j its frame,
    // E + 1 + 2j its trace call. Interleaved: one warm-up frame of each, then --frames rounds of
    // one frame of each, so that a change of load on a shared machine reaches every tracer alike.
    // Blocks: each tracer's warm-up and frames back to back.
    const std::size_t ne = etr.size();
    const std::size_t tracers = ne + 2 * octs.size();
    std::vector<std::vector<double>> ms(tracers);
    std::vector<OctPixel> pixels;
    std::vector<OctHit> hits;
    auto one_frame = [&](std::size_t k) {
      if (k < ne) {
        EmbreeTracer& t = etr[k];
        const auto t0 = std::chrono::steady_clock::now();
        embree::trace_frame(t.scene, t.mode, rays, width, height, scene.triangles.size(), t.hits);
        return ms_since(t0);
      }
      OctConfig& c = octs[(k - ne) / 2];
      const RaysOnly rays_only(c.rays_only);
      if ((k - ne) % 2 == 0)
        return time_frames(*c.backend, *c.ds, frame, 1, pixels).frame_ms.front();
      const auto t0 = std::chrono::steady_clock::now();
      c.backend->trace(*c.ds, tiled_rays, hits);
      return ms_since(t0);
    };
    if (interleaved) {
      for (std::size_t k = 0; k < tracers; ++k) one_frame(k);
      for (int f = 0; f < frames; ++f)
        for (std::size_t k = 0; k < tracers; ++k) ms[k].push_back(one_frame(k));
    } else {
      for (std::size_t k = 0; k < tracers; ++k) {
        one_frame(k);
        for (int f = 0; f < frames; ++f) ms[k].push_back(one_frame(k));
      }
    }
    for (std::size_t k = 0; k < tracers; ++k) {
      Row r = k < ne ? etr[k].row : octs[(k - ne) / 2].row;
      if (k >= ne) r.mode = (k - ne) % 2 == 0 ? "frame" : "trace";
      r.frame = summarize_times(ms[k]);
      std::fprintf(stderr, "%s %s: median %.2f ms (min %.2f, max %.2f); build %.1f ms\n",
                   spec.c_str(), r.tracer().c_str(), r.frame.median, r.frame.min, r.frame.max,
                   r.build.median);
      rows.push_back(r);
    }
  }

  // Ratios against the Embree rows of the same scene, medians of this run.
  auto embree_row = [&](const std::string& scene, const char* call) -> const Row* {
    for (const auto& r : rows)
      if (r.is_embree && r.scene == scene && r.traversal == call) return &r;
    return nullptr;
  };
  const double rays_per_frame = static_cast<double>(width) * height;
  auto mrays = [&](const Row& r) { return rays_per_frame / (r.frame.median * 1e3); };
  const std::string settings = fmt::format(
      "Embree {} (rtcNewDevice config \"{}\"), RTC_SCENE_FLAG_NONE, RTC_BUILD_QUALITY_MEDIUM "
      "(Embree's defaults), default intersect context; triangles as RTC_GEOMETRY_TYPE_TRIANGLE, "
      "points as RTC_GEOMETRY_TYPE_SPHERE_POINT; rtcIntersect1 per ray and rtcIntersect8 per 8 "
      "pixels of a row, over 8x8 tiles. {}x{} primary rays (octrace's camera_rays), {} threads, "
      "{} timed frames after a warm-up ({}), builds: median of {}. Scenes as primary visibility "
      "(no "
      "lights, mirrors or glass): octrace \"frame\" rows render (one ray per pixel, surface fetch, "
      "ambient shading, 48-byte pixel writes), octrace \"trace\" rows only intersect the same "
      "precomputed rays (hit id, t and counters per ray), as Embree frames do, in Embree's order "
      "(tile after tile). time = octrace / "
      "Embree median ms "
      "(above 1: Embree is faster); speed = octrace / Embree Mrays/s = 1 / time. Build: octrace's "
      "octree build plus layout packing, Embree's rtcCommitScene.{}",
      version, embree_config, width, height, nthreads, frames,
      interleaved ? "interleaved: one frame of each tracer per round" : "each tracer in a block",
      build_repeats,
      embree_robust ? " \"Embree robust\" rows: a second Embree scene with RTC_SCENE_FLAG_ROBUST; "
                      "the ratio columns are against the default scene's rows, but for the last, "
                      "time / E1 robust."
                    : "");
  std::string csv =
      "scene,primitives,tracer,backend,layout,traversal,width,height,threads,frames,median_ms,"
      "min_ms,max_ms,mrays_per_s,time_vs_embree1,speed_vs_embree1,time_vs_embree8,speed_vs_"
      "embree8,build_median_ms,build_min_ms,build_max_ms,build_time_vs_embree,layout_bytes,ref_"
      "validated,ref_ties,ref_mismatches,ties_vs_embree1,off_vs_embree1,ties_vs_embree8,off_vs_"
      "embree8,time_vs_embree1_robust\n";
  std::string md = settings +
                   "\n\n| scene | prims | tracer | median ms (min..max) | Mrays/s | time / E1 | "
                   "speed / E1 | time / E8 | speed / E8 | build ms | build time / Embree | "
                   "reference: ties, mismatches | vs E1: ties, off | vs E8: ties, off |" +
                   std::string(embree_robust ? " time / E1 robust |\n" : "\n") +
                   "|---|---:|---|---|---:|---:|---:|---:|---:|---:|---:|---|---|---|" +
                   std::string(embree_robust ? "---:|\n" : "\n");
  for (const auto& r : rows) {
    const Row* e1 = embree_row(r.scene, "rtcIntersect1");
    const Row* e8 = embree_row(r.scene, "rtcIntersect8");
    const Row* e1r = embree_row(r.scene, "robust rtcIntersect1");
    const double e1m = e1 ? e1->frame.median : 0, e8m = e8 ? e8->frame.median : 0;
    const std::string t1r = ratio(r.frame.median, e1r ? e1r->frame.median : 0);
    const std::string t1 = ratio(r.frame.median, e1m), s1 = ratio(e1m, r.frame.median);
    const std::string t8 = ratio(r.frame.median, e8m), s8 = ratio(e8m, r.frame.median);
    const std::string bt = r.is_embree ? "" : ratio(r.build.median, e1 ? e1->build.median : 0);
    const std::string vs1 = r.is_embree ? "" : fmt::format("{}, {}", r.vs1.ties, r.vs1.off);
    const std::string vs8 = r.is_embree ? "" : fmt::format("{}, {}", r.vs8.ties, r.vs8.off);
    csv += fmt::format(
        "{},{},{},{},{},{},{},{},{},{},{:.3f},{:.3f},{:.3f},{:.2f},{},{},{},{},{:.3f},{:.3f},{:.3f}"
        ","
        "{},{},{},{},{},{},{},{},{},{}\n",
        r.scene, r.prims, r.tracer(), r.backend, r.layout, r.traversal, width, height, nthreads,
        frames, r.frame.median, r.frame.min, r.frame.max, mrays(r), t1, s1, t8, s8, r.build.median,
        r.build.min, r.build.max, bt, r.layout_bytes, r.ref.judged, r.ref.ties, r.ref.mismatches,
        r.is_embree ? "" : std::to_string(r.vs1.ties), r.is_embree ? "" : std::to_string(r.vs1.off),
        r.is_embree ? "" : std::to_string(r.vs8.ties), r.is_embree ? "" : std::to_string(r.vs8.off),
        t1r);
    md += fmt::format(
        "| {} | {} | {} | {:.2f} ({:.2f}..{:.2f}) | {:.2f} | {} | {} | {} | {} | {:.1f} | {} | {}, "
        "{} | {} | {} |{}\n",
        std::filesystem::path(r.scene).filename().string(), r.prims, r.tracer(), r.frame.median,
        r.frame.min, r.frame.max, mrays(r), t1, s1, t8, s8, r.build.median, bt, r.ref.ties,
        r.ref.mismatches, vs1, vs8, embree_robust ? " " + t1r + " |" : "");
  }
  bench::write_tables(csv_path, csv, md_path, md);
  return 0;
}

}  // namespace
}  // namespace octrace

int main(int argc, char** argv) {
  return octrace::bench::guarded_main("bench_peer", octrace::run, argc, argv);
}
