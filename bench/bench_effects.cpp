// What the Whitted effects cost, and what specialisation and the any-hit shadow query save
// (issue 8): per scene and backend, one layout,
//   - the specialised kernel (the scene's own feature mask) against the generic one (every bit),
//     as the ratio generic / specialised of median frame times measured in this run;
//   - shadow rays through the any-hit occlusion query against closest-hit queries (ratio
//     closest / any-hit), same run;
//   - rays of each type per frame.
// Before anything is timed, every configuration's image is checked against the double-precision
// reference's Whitted image (the conformance tolerance) and the variants are checked to agree bit
// for bit; a failure aborts the run.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "bench_main.h"
#include "octrace/error.h"
#include "octrace/frame_timing.h"
#include "octrace/image_io.h"
#include "octrace/pipeline.h"
#include "octrace/reference_image.h"
#include "octrace/registry.h"
#include "octrace/scenes.h"

namespace octrace {
namespace {

struct Timed {
  TimeSummary t;
  std::vector<OctPixel> pixels;
  std::string variant;
};

Timed timed(Backend& b, const PreparedScene& p, const FrameParams& f, int frames) {
  Timed out;
  auto ds = b.upload(p);
  out.variant = ds->variant;
  b.render(*ds, f, out.pixels);  // warm-up
  out.t = summarize_times(time_frames(b, *ds, f, frames, out.pixels).frame_ms);
  return out;
}

bool same_pixels(const std::vector<OctPixel>& a, const std::vector<OctPixel>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(OctPixel)) == 0;
}

int run(int argc, char** argv) {
  CLI::App app{"octrace effects benchmark: specialised vs generic, any-hit vs closest-hit shadows"};
  std::vector<std::string> scenes{"builtin:default"}, backends{"tbb"};
  std::string layout = "hash", csv_path, md_path;
  unsigned width = 256, height = 256;
  int frames = 10, max_depth = 6, max_prims = 12;
  app.add_option("--scenes", scenes, "scene specs")->delimiter(',');
  app.add_option("--backends", backends)->delimiter(',');
  app.add_option("--layout", layout);
  app.add_option("--width", width);
  app.add_option("--height", height);
  app.add_option("--frames", frames, "timed frames per configuration");
  app.add_option("--max-depth", max_depth);
  app.add_option("--max-prims-per-leaf", max_prims);
  app.add_option("--csv", csv_path, "CSV output");
  app.add_option("--md", md_path, "Markdown table output");
  CLI11_PARSE(app, argc, argv);
  if (frames < 1) throw OptionError("--frames", "must be at least 1");

  std::string csv =
      "scene,backend,layout,features,variant,spec_median_ms,spec_min_ms,spec_max_ms,"
      "generic_median_ms,generic_min_ms,generic_max_ms,generic_over_spec,closest_median_ms,"
      "closest_over_anyhit,primary_per_frame,shadow_per_frame,reflection_per_frame,"
      "refraction_per_frame,psnr_vs_reference_db\n";
  std::string md =
      "| scene | backend | features | variant | specialised ms (min..max) | generic ms (min..max) "
      "| generic / spec | closest-hit shadows ms | closest / any-hit | rays per frame: primary, "
      "shadow, reflection, refraction | PSNR vs reference |\n|---|---|---|---|---|---|---|---|---|"
      "---|---|\n";
  for (const auto& spec : scenes) {
    const Scene scene = load_scene(spec);
    const Camera cam = scene.camera ? *scene.camera : default_camera_for(scene.bounds());
    const FrameParams frame = make_frame(cam, scene.lights, scene.background, width, height);
    FrameParams closest = frame;
    closest.frame.shadow_query = OCT_SHADOW_QUERY_CLOSEST_HIT;
    const RefImage ref =
        reference_image(scene, frame,
                        RefShadeOptions{scene.features(), frame.frame.max_bounces,
                                        static_cast<double>(frame.frame.min_weight)});
    PipelineOptions o;
    o.layout = parse_layout(layout);
    o.octree.max_depth = max_depth;
    o.octree.max_prims_per_leaf = scene.triangles.empty() ? 1 : max_prims;
    const PreparedRun own = prepare_run(scene, o);
    o.features = OCT_FEATURE_ALL;
    const PreparedRun generic = prepare_run(scene, o);
    for (const auto& bname : backends) {
      const std::unique_ptr<Backend> backend = bench::backend_or_skip(bname);
      if (!backend) continue;
      const Timed s = timed(*backend, own.prepared, frame, frames);
      const Timed g = timed(*backend, generic.prepared, frame, frames);
      const Timed c = timed(*backend, own.prepared, closest, frames);
      // The conformance tests' tolerance (docs/cross-checks.md).
      const double psnr = image_psnr_rgb(ref.color, s.pixels);
      const double off = image_diff_fraction(ref.color, s.pixels, 0.05);
      if (!(off <= 0.005) || !(psnr >= 40.0))
        throw Error(
            fmt::format("validation failed: {} {}: {:.1f} dB, {:.3f}% of pixels off "
                        "against the reference",
                        spec, bname, psnr, 100.0 * off));
      if (!same_pixels(s.pixels, g.pixels))
        throw Error(fmt::format("validation failed: {} {}: variant {} differs from {}", spec, bname,
                                s.variant, g.variant));
      if (!same_pixels(s.pixels, c.pixels))
        throw Error(fmt::format("validation failed: {} {}: closest-hit shadows change the image",
                                spec, bname));
      const RayCounts n = count_rays(s.pixels);
      const std::uint64_t rays[4] = {n.primary, n.shadow, n.reflection, n.refraction};
      const std::string features = fmt::format("0x{:x}", own.prepared.info.features);
      csv += fmt::format(
          "{},{},{},{},{},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f},"
          "{:.3f},{},{},{},{},{:.1f}\n",
          spec, bname, layout, features, s.variant, s.t.median, s.t.min, s.t.max, g.t.median,
          g.t.min, g.t.max, g.t.median / s.t.median, c.t.median, c.t.median / s.t.median, rays[0],
          rays[1], rays[2], rays[3], psnr);
      md += fmt::format(
          "| {} | {} | {} | {} | {:.2f} ({:.2f}..{:.2f}) | {:.2f} ({:.2f}..{:.2f}) | "
          "{:.3f} | {:.2f} | {:.3f} | {}, {}, {}, {} | {:.0f} dB |\n",
          spec, bname, features, s.variant, s.t.median, s.t.min, s.t.max, g.t.median, g.t.min,
          g.t.max, g.t.median / s.t.median, c.t.median, c.t.median / s.t.median, rays[0], rays[1],
          rays[2], rays[3], psnr);
      std::fprintf(stderr,
                   "%s %s: specialised %.2f ms, generic %.2f ms, closest-hit shadows %.2f ms\n",
                   spec.c_str(), bname.c_str(), s.t.median, g.t.median, c.t.median);
    }
  }
  bench::write_tables(csv_path, csv, md_path, md);
  return 0;
}

}  // namespace
}  // namespace octrace

int main(int argc, char** argv) {
  return octrace::bench::guarded_main("bench_effects", octrace::run, argc, argv);
}
