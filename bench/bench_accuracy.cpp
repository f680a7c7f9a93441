// The accuracy study (docs/accuracy.md): each scene rendered under each accuracy setting on each
// backend, timed as a ratio to the default setting measured in the same run, and its error
// measured against a converged reference (the double-precision reference tracer, watertight by
// construction, many stratified samples per pixel): image RMSE and PSNR, primary hits that the
// judge calls mismatches, holes (rays aimed at the vertices and edge midpoints of closed meshes
// that get through), acne (secondary rays that hit the surface they leave, from the kernel's own
// origins for the setting) and NaN pixels. The default setting is validated before anything is
// timed: its primary hits may not disagree with the reference. Writes one CSV, a Markdown table
// and, with --plot-dir, an error-against-time Pareto plot per scene and backend (gnuplot).
#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "bench_main.h"
#include "octrace/accuracy.h"
#include "octrace/aimed_rays.h"
#include "octrace/error.h"
#include "octrace/frame_timing.h"
#include "octrace/host_kernel.h"
#include "octrace/pipeline.h"
#include "octrace/reference.h"
#include "octrace/reference_image.h"
#include "octrace/registry.h"
#include "octrace/scenes.h"

namespace octrace {
namespace {

struct Setting {
  std::string name;
  AccuracyOptions accuracy;
  std::string offset = "error-bound";
  std::uint32_t spp = 1;
  std::uint32_t max_bounces = kDefaultMaxBounces;
};

// The --spp settings of every scene's list, and the most of them (the reference must take at least
// four times as many samples).
constexpr std::array<std::uint32_t, 2> kSppSettings{4, 16};
constexpr std::uint32_t kMostSettingSpp =
    *std::max_element(kSppSettings.begin(), kSppSettings.end());

std::vector<Setting> settings_for(const Scene& s) {
  std::vector<Setting> v{{"default", {}}};
  if (!s.triangles.empty()) v.push_back({"triangle=mt", {TriangleTest::MollerTrumbore}});
  if (!s.spheres.empty())
    v.push_back({"sphere=quadratic", {TriangleTest::Watertight, SphereTest::Quadratic}});
  v.push_back({"box=plain", {TriangleTest::Watertight, SphereTest::Robust, BoxTest::Plain}});
  v.push_back({"offset=epsilon", {}, "epsilon"});
  v.push_back({"offset=none", {}, "none"});
  for (const std::uint32_t n : kSppSettings)
    v.push_back({"spp=" + std::to_string(n), {}, "error-bound", n});
  v.push_back({"max-bounces=1", {}, "error-bound", 1, 1});
  v.push_back({"all-cheap",
               {TriangleTest::MollerTrumbore, SphereTest::Quadratic, BoxTest::Plain},
               "epsilon"});
  return v;
}

struct SceneSpec {
  std::string name, spec;
  glm::dvec3 offset{0.0};  // the scene and camera moved by this
};

Scene make_scene(const SceneSpec& sp) {
  Scene s = load_scene(sp.spec);
  if (!s.camera) s.camera = default_camera_for(s.bounds());
  if (s.lights.empty()) s.lights.push_back(default_light_for(s.bounds()));
  if (sp.offset != glm::dvec3(0.0)) s = translate_scene(s, sp.offset);
  return s;
}

struct Row {
  std::string scene, backend, setting;
  double median = 0, min = 0, max = 0, ratio = 0;
  double rmse = 0, psnr = 0;
  std::size_t pixels = 0, mismatches = 0, ties = 0, nan_pixels = 0;
  std::size_t aimed = 0, holes = 0, secondary = 0, acne = 0;
};

// Secondary rays leaving the primary hits of the frame (sample 0), two per hit in random
// directions on the side of the surface the ray came from, from the origin the setting's offset
// mode gives (spawn_origin, spawn_tmin). `source` receives the primitive each leaves.
std::vector<OctRay> secondary_probe(const PreparedScene& p, const FrameParams& frame,
                                    const std::vector<OctHit>& primary, const OffsetOptions& offset,
                                    std::vector<int>& source) {
  static const OctLight no_light{};
  const OctKernelGlobals kg = host_kernel_globals(p, &no_light);
  const std::vector<OctRay> cam = camera_rays(frame);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<OctRay> rays;
  for (std::size_t i = 0; i < primary.size(); ++i) {
    if (primary[i].prim < 0) continue;
    const OctVec3 org = vec3_make(cam[i].org_tmin.x, cam[i].org_tmin.y, cam[i].org_tmin.z);
    const OctVec3 dir = vec3_make(cam[i].dir_tmax.x, cam[i].dir_tmax.y, cam[i].dir_tmax.z);
    const OctSurface s = surface_at(&kg, org, dir, primary[i].prim, primary[i].t);
    for (int k = 0; k < 2; ++k) {
      OctVec3 w = vec3_normalize(vec3_make(u(rng), u(rng), u(rng)));
      if (vec3_dot(w, s.ng) < 0.0f) w = vec3_scale(w, -1.0f);
      if (!(vec3_dot(w, s.ng) > 0.0f)) continue;
      const OctVec3 po = spawn_origin(offset.mode, &s, w);
      const float tmin = spawn_tmin(offset.mode, offset.epsilon, w);
      rays.push_back(OctRay{float4{po.x, po.y, po.z, tmin}, float4{w.x, w.y, w.z, INFINITY}});
      source.push_back(primary[i].prim);
    }
  }
  return rays;
}

std::string plot_script(const std::string& csv, const std::string& png, const std::string& title) {
  // Columns of the CSV: scene,backend,setting,median_ms,min_ms,max_ms,time_ratio,rmse,...
  return fmt::format(
      "set datafile separator ','\n"
      "set terminal pngcairo size 900,600 noenhanced\n"
      "set output '{}'\n"
      "set title '{}'\n"
      "set xlabel 'frame time / default frame time (same run)'\n"
      "set ylabel 'RMSE against the converged reference (linear RGB)'\n"
      "set logscale y\n"
      "set grid\n"
      "set key off\n"
      "plot '{}' every ::1 using 7:8 with points pt 7 ps 1.5, "
      "'' every ::1 using 7:8:3 with labels offset 1,0.6 left\n",
      png, title, csv);
}

int run(int argc, char** argv) {
  CLI::App app{"octrace accuracy study: every accuracy setting, its time and its error"};
  std::vector<std::string> backends{"tbb", "opencl", "cuda"};
  bool quick = false;
  unsigned size = 96;
  std::uint32_t reference_spp = 64;
  int frames = 5;
  std::string csv_path, md_path, plot_dir;
  app.add_option("--backends", backends, "backends to run (those unavailable are skipped)")
      ->delimiter(',');
  app.add_flag("--quick", quick,
               "a seconds-long run for the test suite (16x16, 2 frames, two scenes)");
  app.add_option("--size", size, "image width and height");
  app.add_option("--reference-spp", reference_spp, "samples per pixel of the converged reference");
  app.add_option("--frames", frames, "timed frames per setting");
  app.add_option("--csv", csv_path, "CSV output");
  app.add_option("--md", md_path, "Markdown table output");
  app.add_option("--plot-dir", plot_dir, "write a Pareto plot PNG per scene and backend here");
  CLI11_PARSE(app, argc, argv);
  std::vector<SceneSpec> scenes = {{"sphere3", "builtin:sphere:3"},
                                   {"sphere3_far", "builtin:sphere:3", {1.0e4, -3.0e3, 7.0e3}},
                                   {"points2k", "builtin:points:2000:7"},
                                   {"room", "builtin:room"}};
  if (quick) {
    size = 16;
    reference_spp = 64;
    frames = 2;
    scenes.resize(2);
  }
  check_spp(reference_spp);
  // The reference must be converged relative to every setting, or a setting with as many samples
  // would match it sample for sample (the same camera code draws both).
  const std::uint32_t most_spp = kMostSettingSpp;
  if (reference_spp < 4 * most_spp)
    throw OptionError("--reference-spp", fmt::format("{} is below 4 times the {} samples of the "
                                                     "largest setting",
                                                     reference_spp, most_spp));
  if (frames < 1) throw OptionError("--frames", "must be at least 1");

  std::vector<Row> rows;
  for (const SceneSpec& sp : scenes) {
    const Scene scene = make_scene(sp);
    FrameParams base = make_frame(*scene.camera, scene.lights, scene.background, size, size);
    FrameParams conv = base;
    apply_frame_accuracy(conv.frame, OffsetOptions{}, reference_spp);
    const RefShadeOptions shade{scene.features(), base.frame.max_bounces,
                                static_cast<double>(base.frame.min_weight)};
    std::fprintf(stderr, "%s: converged reference, %u spp...\n", sp.name.c_str(), reference_spp);
    const RefImage converged = reference_image(scene, conv, shade);
    const ReferenceTracer ref(scene);
    const std::vector<OctRay> cam = camera_rays(base);
    std::vector<RefHit> exact(cam.size());
    tbb::parallel_for(std::size_t{0}, cam.size(),
                      [&](std::size_t i) { exact[i] = ref.closest(cam[i]); });
    // Holes: rays aimed at the vertices and edge midpoints where the meshes are closed.
    const AimTargets targets = mesh_aim_targets(scene);
    const AimedRays aimed = aim_from_around(
        targets, 2, 60.0, 2.0 * glm::length(scene.bounds().hi - scene.bounds().lo), 11);
    for (const std::string& bname : backends) {
      auto backend = bench::backend_or_skip(bname);
      if (!backend) continue;
      double default_median = 0;
      for (const Setting& st : settings_for(scene)) {
        PipelineOptions po;
        po.accuracy = st.accuracy;
        po.octree.max_prims_per_leaf = scene.triangles.empty() ? 1 : 8;
        const PreparedRun run = prepare_run(scene, po);
        auto ds = backend->upload(run.prepared);
        FrameParams frame = base;
        const OffsetOptions offset = parse_offset(st.offset);
        apply_frame_accuracy(frame.frame, offset, st.spp);
        frame.frame.max_bounces = st.max_bounces;
        Row r{sp.name, bname, st.name};
        // A pixel's hit is its sample 0's: with more samples that ray is jittered, so the
        // reference answers are those of this frame's own rays.
        std::vector<OctRay> own_rays;
        std::vector<RefHit> own_exact;
        if (st.spp > 1) {
          own_rays = camera_rays(frame);
          own_exact.resize(own_rays.size());
          tbb::parallel_for(std::size_t{0}, own_rays.size(),
                            [&](std::size_t i) { own_exact[i] = ref.closest(own_rays[i]); });
        }
        const std::vector<OctRay>& rays = st.spp > 1 ? own_rays : cam;
        const std::vector<RefHit>& answers = st.spp > 1 ? own_exact : exact;
        std::vector<OctPixel> px;
        backend->render(*ds, frame, px);  // warm-up, and the image judged
        r.pixels = px.size();
        double se = 0;
        for (std::size_t i = 0; i < px.size(); ++i) {
          const float c[3] = {px[i].color.x, px[i].color.y, px[i].color.z};
          bool nan = false;
          for (int k = 0; k < 3; ++k) {
            nan = nan || !std::isfinite(c[k]);
            const double d = (std::isfinite(c[k]) ? c[k] : 0.0) - converged.color[i][k];
            se += d * d;
          }
          r.nan_pixels += nan;
          const HitVerdict v = judge_hit(ref, rays[i], px[i].hit, answers[i]);
          r.mismatches += v == HitVerdict::Mismatch;
          r.ties += v == HitVerdict::Tie;
        }
        r.rmse = std::sqrt(se / (3.0 * static_cast<double>(px.size())));
        r.psnr = image_psnr_rgb(converged.color, px);
        if (st.name == "default" && r.mismatches != 0)
          throw Error(
              fmt::format("validation failed: {} on {}: {} primary hits of the default "
                          "setting disagree with the reference",
                          sp.name, bname, r.mismatches));
        if (!aimed.rays.empty()) {
          std::vector<OctHit> h;
          backend->trace(*ds, aimed.rays, h);
          r.aimed = h.size();
          for (const OctHit& x : h) r.holes += x.prim < 0;
        }
        std::vector<OctHit> primary(px.size());
        for (std::size_t i = 0; i < px.size(); ++i) primary[i] = px[i].hit;
        std::vector<int> source;
        const std::vector<OctRay> sec =
            secondary_probe(run.prepared, frame, primary, offset, source);
        std::vector<OctHit> sh;
        backend->trace(*ds, sec, sh);
        r.secondary = sh.size();
        for (std::size_t i = 0; i < sh.size(); ++i) r.acne += sh[i].prim == source[i];
        const FrameTimes t = time_frames(*backend, *ds, frame, frames, px);
        const TimeSummary ts = summarize_times(t.frame_ms);
        r.median = ts.median;
        r.min = ts.min;
        r.max = ts.max;
        if (st.name == "default") default_median = ts.median;
        r.ratio = default_median > 0 ? ts.median / default_median : 0.0;
        rows.push_back(r);
        std::fprintf(stderr,
                     "  %s %s %s: %.2f ms (x%.2f), RMSE %.4g, holes %zu/%zu, acne %zu/%zu\n",
                     sp.name.c_str(), bname.c_str(), st.name.c_str(), r.median, r.ratio, r.rmse,
                     r.holes, r.aimed, r.acne, r.secondary);
      }
    }
  }

  std::string csv =
      "scene,backend,setting,median_ms,min_ms,max_ms,time_ratio,rmse,psnr_db,pixels,mismatches,"
      "ties,nan_pixels,aimed_rays,holes,secondary_rays,acne\n";
  std::string md = fmt::format(
      "{}x{} pixels; reference: double precision, {} spp; time: median of {} frames, ratio to "
      "the default setting of the same scene and backend in this run.\n\n"
      "| scene | backend | setting | median ms (min-max) | time ratio | RMSE | PSNR dB | "
      "hit mismatches | holes / aimed rays | acne / secondary rays | NaN pixels |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|\n",
      size, size, reference_spp, frames);
  for (const Row& r : rows) {
    csv += fmt::format(
        "{},{},{},{:.4f},{:.4f},{:.4f},{:.4f},{:.6g},{:.3f},{},{},{},{},{},{},{},{}\n", r.scene,
        r.backend, r.setting, r.median, r.min, r.max, r.ratio, r.rmse, r.psnr, r.pixels,
        r.mismatches, r.ties, r.nan_pixels, r.aimed, r.holes, r.secondary, r.acne);
    md += fmt::format(
        "| {} | {} | {} | {:.2f} ({:.2f}-{:.2f}) | {:.2f} | {:.4g} | {:.1f} | {} | {} / {} | {} / "
        "{} "
        "| {} |\n",
        r.scene, r.backend, r.setting, r.median, r.min, r.max, r.ratio, r.rmse, r.psnr,
        r.mismatches, r.holes, r.aimed, r.acne, r.secondary, r.nan_pixels);
  }
  bench::write_tables(csv_path, csv, md_path, md);
  if (!plot_dir.empty()) {
    for (std::size_t i = 0; i < rows.size();) {
      std::size_t j = i;
      std::string part = csv.substr(0, csv.find('\n') + 1);
      while (j < rows.size() && rows[j].scene == rows[i].scene &&
             rows[j].backend == rows[i].backend) {
        const Row& r = rows[j++];
        part += fmt::format("{},{},{},{:.4f},{:.4f},{:.4f},{:.4f},{:.6g}\n", r.scene, r.backend,
                            r.setting, r.median, r.min, r.max, r.ratio, std::max(r.rmse, 1e-9));
      }
      const std::string base = plot_dir + "/accuracy_" + rows[i].scene + "_" + rows[i].backend;
      write_file_atomic(base + ".csv", part);
      write_file_atomic(base + ".gp", plot_script(base + ".csv", base + ".png",
                                                  rows[i].scene + " on " + rows[i].backend +
                                                      ": error against time per accuracy setting"));
      if (std::system(fmt::format("gnuplot '{}.gp'", base).c_str()) != 0)
        throw Error(fmt::format("gnuplot failed on {}.gp", base));
      i = j;
    }
  }
  return 0;
}

}  // namespace
}  // namespace octrace

int main(int argc, char** argv) {
  return octrace::bench::guarded_main("bench_accuracy", octrace::run, argc, argv);
}
