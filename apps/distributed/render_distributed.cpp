// `octrace render` over the ranks of a job (docs/distributed.md): every rank loads the scene and
// builds its own octree, the bands of the image (or of every frame of a camera path) go to the
// ranks by band_scheduler.h, and rank 0 gathers the pixels and writes every output. A band is
// rendered by the kernel's row-band entry (OctFrame.first_row / row_count), whose pixels are those
// of the whole frame bit for bit, so the gathered image equals a one-process render's.
#include <fmt/format.h>

#include <cstdio>
#include <cstring>
#include <exception>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <regex>
#include <type_traits>

#include "api_detail.h"
#include "band_scheduler.h"
#include "job.h"
#include "octrace/error.h"
#include "octrace/image_io.h"
#include "octrace/scenes.h"
#include "octrace/timing.h"
#include "output_files.h"
#include "progress.h"
#include "render_command.h"

namespace octrace::cli {

namespace {

using dist::Band;
using dist::Job;

// The file name of frame i from a pattern with one %d or %0Nd (N up to 9).
class FramePattern {
 public:
  FramePattern(const char* option, const std::string& pattern) {
    static const std::regex token("%(0[1-9])?d");
    std::smatch m;
    if (!std::regex_search(pattern, m, token))
      throw OptionError(option, fmt::format("'{}' needs %d or %0Nd (e.g. frame%04d.png) for the "
                                            "frame number of --frames-from",
                                            pattern));
    prefix_ = m.prefix();
    suffix_ = m.suffix();
    width_ = m[1].matched ? m[1].str()[1] - '0' : 0;
    if (prefix_.find('%') != std::string::npos || suffix_.find('%') != std::string::npos)
      throw OptionError(option,
                        fmt::format("'{}' may have one %d or %0Nd and no other %", pattern));
  }
  std::string name(std::size_t i) const {
    return prefix_ + fmt::format("{:0{}}", i, width_) + suffix_;
  }

 private:
  std::string prefix_, suffix_;
  int width_ = 0;
};

// What rank 0 keeps of an image: its sRGB bytes (what the PNG holds), the primary hits when
// --hits asks for them, and the counts of the statistics.
struct Gathered {
  std::vector<std::uint8_t> rgb;
  std::vector<OctHit> hits;
  api::detail::ImageCounts counts;
  void resize(std::uint32_t w, std::uint32_t h, bool with_hits) {
    rgb.assign(static_cast<std::size_t>(w) * h * 3, 0);
    if (with_hits) hits.assign(static_cast<std::size_t>(w) * h, OctHit{});
  }
};

static_assert(std::is_trivially_copyable_v<api::detail::ImageCounts>);

// A band as it travels: its counts, then 3 sRGB bytes a pixel (to_srgb8, what encode_png writes),
// then, with --hits, each pixel's primary hit as prim and t (what the hits file holds): 3 or 11
// bytes a pixel instead of the 64 of an OctPixel.
void pack_band(const std::vector<OctPixel>& px, bool with_hits, std::vector<std::uint8_t>& out) {
  const api::detail::ImageCounts c = api::detail::count_image(px.data(), px.size());
  std::size_t at = out.size();
  out.resize(at + sizeof c + px.size() * (3 + (with_hits ? 8 : 0)));
  std::memcpy(out.data() + at, &c, sizeof c);
  at += sizeof c;
  for (const OctPixel& p : px) {
    out[at++] = to_srgb8(p.color.x);
    out[at++] = to_srgb8(p.color.y);
    out[at++] = to_srgb8(p.color.z);
  }
  if (!with_hits) return;
  for (const OctPixel& p : px) {
    std::memcpy(out.data() + at, &p.hit.prim, 4);
    std::memcpy(out.data() + at + 4, &p.hit.t, 4);
    at += 8;
  }
}

void unpack_band(const std::uint8_t* data, std::size_t size, const Band& b, std::uint32_t width,
                 Gathered& g) {
  const std::size_t n = static_cast<std::size_t>(width) * b.row_count;
  const bool with_hits = !g.hits.empty();
  const std::size_t expect = sizeof(api::detail::ImageCounts) + n * (3 + (with_hits ? 8 : 0));
  if (size != expect)
    throw Error(fmt::format("a band of frame {} rows {}..{} came as {} bytes, not {}", b.frame,
                            b.first_row, b.first_row + b.row_count - 1, size, expect));
  api::detail::ImageCounts c;
  std::memcpy(&c, data, sizeof c);
  g.counts += c;
  data += sizeof c;
  const std::size_t first = static_cast<std::size_t>(b.first_row) * width;
  std::memcpy(g.rgb.data() + 3 * first, data, 3 * n);
  data += 3 * n;
  if (!with_hits) return;
  for (std::size_t i = 0; i < n; ++i, data += 8) {
    OctHit& h = g.hits[first + i];
    std::memcpy(&h.prim, data, 4);
    std::memcpy(&h.t, data + 4, 4);
  }
}

// Everything a rank sets up before the ranks work together.
struct Setup {
  std::optional<api::Scene> scene;
  std::optional<api::Renderer> renderer;
  std::vector<api::View> views;
  std::vector<FrameParams> frames;  // the kernel frame of each view
  OutputFiles outputs;              // rank 0: the outputs written at the end
  std::optional<FramePattern> png_names, hit_names;
};

// The options that decide the image: every rank must give the same, while each may pick its own
// --backend, --device, --block and --threads (docs/distributed.md).
std::string image_options(const RenderArgs& a) {
  const SceneOptions& s = a.scene;
  const ViewOptions& v = a.view;
  return fmt::format(
             "{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}",
             s.scene, s.layout, s.traversal, s.max_depth, s.max_prims_per_leaf, s.max_layout_mb,
             s.normals, s.features, s.triangle, s.sphere, s.box, v.eye, v.target, v.up,
             v.fov.value_or(-1.0f), v.width, v.height, v.max_bounces, v.spp, v.offset, a.output,
             a.frames.value_or(0), a.stats_json, a.hits, a.frames_from, a.band_rows.value_or(0)) +
         (a.dedicated_coordinator ? "|coordinator" : "");
}

void set_up(const RenderArgs& a, Job& job, Setup& s) {
  const bool root = job.rank() == 0;
  if (a.frames && *a.frames < 1)
    throw OptionError("--frames", fmt::format("{} is not a positive count", *a.frames));
  if (a.band_rows && *a.band_rows < 1) throw OptionError("--band-rows", "must be at least 1");
  if (a.dedicated_coordinator && job.size() < 2)
    throw OptionError("--dedicated-coordinator", "needs at least 2 ranks (one to render)");
  apply_memory_budget(a.scene);
  const bool sequence = !a.frames_from.empty();
  if (sequence) {
    s.png_names.emplace("-o", a.output);
    if (!a.hits.empty()) s.hit_names.emplace("--hits", a.hits);
  }
  std::vector<std::string> inputs = scene_input_paths(a.scene);
  if (sequence) inputs.push_back(a.frames_from);
  if (root) {
    if (!sequence) s.outputs.add("-o", a.output);
    if (!a.stats_json.empty()) s.outputs.add("--stats-json", a.stats_json);
    if (!sequence && !a.hits.empty()) s.outputs.add("--hits", a.hits);
    s.outputs.check_not_inputs(inputs);
    require_image_memory(a.view, sizeof(OctPixel) + 3 + (a.hits.empty() ? 0 : sizeof(OctHit)));
  }
  s.scene.emplace(load_scene_with_progress(a.scene));
  if (root) s.outputs.check_not_inputs(s.scene->input_files());
  const api::Settings settings = to_settings(a.scene);
  const api::View base = to_view(a.view);
  if (sequence) {
    for (const PathCamera& p : load_camera_path(a.frames_from)) {
      const Camera& c = p.camera;
      api::View v = base;
      v.eye = {c.eye.x, c.eye.y, c.eye.z};
      v.target = {c.target.x, c.target.y, c.target.z};
      if (p.has_up) v.up = {c.up.x, c.up.y, c.up.z};
      if (p.has_fov) v.fov = c.fov_deg;
      s.views.push_back(v);
    }
    if (root) {
      // Each frame's file is checked now (its folder exists and is writable, it is not an input),
      // and written atomically when the frame is complete.
      for (std::size_t i = 0; i < s.views.size(); ++i) {
        OutputFiles check;
        check.add("-o", s.png_names->name(i));
        if (s.hit_names) check.add("--hits", s.hit_names->name(i));
        check.check_not_inputs(inputs);
        check.check_not_inputs(s.scene->input_files());
        if (!a.stats_json.empty() && same_file(a.stats_json, s.png_names->name(i)))
          throw OptionError("--stats-json", "is the same file as a frame of -o");
      }
    }
  } else {
    s.views.push_back(base);
  }
  (void)api::detail::pipeline_options(settings, s.scene->data().scene);
  for (const api::View& v : s.views) {
    api::check_view(*s.scene, v);
    s.frames.push_back(api::detail::make_view_frame(s.scene->data().scene, v));
  }
  Progress p("building octree");
  s.renderer.emplace(*s.scene, settings);
}

// Runs `f` on every rank: an error on any rank before the ranks work together ends all of them,
// each with a message (the failing rank's own, the others' pointing to it), none left waiting.
void agree(Job& job, const std::function<void()>& f) {
  std::exception_ptr mine;
  try {
    f();
  } catch (...) {
    mine = std::current_exception();
  }
  if (job.all_ok(!mine)) return;
  if (mine) {
    if (job.size() > 1)
      std::fprintf(stderr, "octrace: rank %d of %d (%s) failed:\n", job.rank(), job.size(),
                   job.host().c_str());
    std::rethrow_exception(mine);
  }
  throw Error(
      fmt::format("rank {}: stopped because another rank failed (see its message)", job.rank()));
}

// Runs `f` once the ranks work together: an error there ends the whole job at once.
template <class F>
auto together(Job& job, F&& f) -> decltype(f()) {
  if (job.size() == 1) return f();
  try {
    return f();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "octrace: error: rank %d of %d (%s): %s\n", job.rank(), job.size(),
                 job.host().c_str(), e.what());
    job.abort(2);
    throw;  // not reached: abort ends the process
  }
}

}  // namespace

int run_render_distributed(const RenderArgs& a, Job& job) {
  const bool root = job.rank() == 0;
  const bool sequence = !a.frames_from.empty();
  Setup s;
  agree(job, [&] { set_up(a, job, s); });
  api::detail::RendererData& d = s.renderer->data();
  const std::uint32_t width = a.view.width, height = a.view.height;

  // The ranks must agree on the image; each may run its own backend.
  const std::vector<std::uint64_t> sigs =
      job.all_gather(static_cast<std::uint64_t>(std::hash<std::string>{}(image_options(a))));
  agree(job, [&] {
    for (int r = 1; r < job.size(); ++r)
      if (sigs[static_cast<std::size_t>(r)] != sigs[0])
        throw Error(
            fmt::format("rank {} was given other options than rank 0 (only --backend, "
                        "--device, --block and --threads may differ between ranks)",
                        r));
  });
  const std::vector<std::string> backends = job.all_gather(s.renderer->backend());
  const std::vector<std::string> hosts = job.all_gather(job.host());
  const std::vector<double> build_ms = job.all_gather(d.run.build_ms);
  if (root && job.size() > 1)
    for (const std::string& b : backends)
      if (b != backends[0]) {
        std::fprintf(stderr,
                     "octrace: note: the ranks run different backends; the image is then as close "
                     "to a one-process render as those backends are to each other (docs/"
                     "cross-checks.md), not bit-identical\n");
        break;
      }

  const std::uint32_t band_rows = a.band_rows.value_or(dist::default_band_rows(height, job.size()));
  const std::vector<Band> bands =
      dist::plan_bands(static_cast<std::uint32_t>(s.views.size()), height, band_rows);
  double kernel_ms = 0.0;  // this rank's backend kernel time in the current run
  const bool with_hits = !a.hits.empty();
  std::vector<OctPixel> px;
  const auto render = [&](const Band& b, std::vector<std::uint8_t>& out) {
    const FrameParams fp = frame_band(s.frames[b.frame], b.first_row, b.row_count);
    kernel_ms += d.backend->render(*d.device_scene, fp, px).kernel_ms;
    pack_band(px, with_hits, out);
  };

  // Rank 0's images being gathered: the one image, or the frames of the sequence still open.
  struct Open {
    Gathered g;
    std::uint32_t rows = 0;
  };
  std::map<std::uint32_t, Open> open;
  api::detail::ImageCounts seq_counts;
  Gathered image;
  const auto finish_frame = [&](std::uint32_t f, Gathered& g) {
    if (!sequence) {
      std::swap(image, g);
      return;
    }
    seq_counts += g.counts;
    write_file_atomic(s.png_names->name(f),
                      encode_png_rgb8(s.png_names->name(f), g.rgb, width, height));
    if (s.hit_names)
      write_file_atomic(s.hit_names->name(f),
                        encode_hits(s.hit_names->name(f), g.hits, width, height));
  };
  const auto deliver = [&](const Band& b, const std::uint8_t* data, std::size_t size) {
    Open& o = open[b.frame];
    if (o.g.rgb.empty()) o.g.resize(width, height, with_hits);
    unpack_band(data, size, b, width, o.g);
    o.rows += b.row_count;
    if (o.rows == height) {
      finish_frame(b.frame, o.g);
      open.erase(b.frame);
    }
  };

  // One run of every band, timed on rank 0 from a common start.
  FrameTimes times;
  dist::RankWork work;
  double comm_ms = 0.0;
  const auto run_all = [&] {
    job.barrier();
    const double comm0 = job.comm_ms();
    kernel_ms = 0.0;
    const auto t0 = SteadyClock::now();
    work = together(job, [&] {
      return dist::run_bands(job, bands, width, render, deliver, !a.dedicated_coordinator);
    });
    const double wall = ms_since(t0);
    comm_ms = job.comm_ms() - comm0;
    times.frame_ms.push_back(wall);
    times.kernel_ms.push_back(kernel_ms);
  };
  const int runs = sequence ? 1 : a.frames.value_or(1);
  {
    Progress p("rendering", static_cast<std::size_t>(runs));
    if (!sequence && a.frames) {
      run_all();  // the warm-up, as the one-process --frames renders one
      times = {};
    }
    for (int i = 0; i < runs; ++i) {
      run_all();
      p.update(static_cast<std::size_t>(i + 1));
    }
  }

  // Every rank's share of the last run, for the statistics.
  const std::vector<std::uint64_t> rank_pixels = job.all_gather(work.pixels);
  const std::vector<std::uint64_t> rank_bands = job.all_gather(work.bands);
  const std::vector<double> rank_render_ms = job.all_gather(work.render_ms);
  const std::vector<double> rank_comm_ms = job.all_gather(comm_ms);
  if (!root) return 0;

  return together(job, [&] {
    nlohmann::json& j = d.stats;
    if (sequence) {
      const double seq_ms = times.frame_ms.back();
      const RayCounts& r = seq_counts.rays;
      j["width"] = width;
      j["height"] = height;
      j["frames"] = s.views.size();
      j["sequence_ms"] = seq_ms;
      j["frames_per_s"] = seq_ms > 0 ? 1e3 * static_cast<double>(s.views.size()) / seq_ms : 0.0;
      j["mrays"] = seq_ms > 0 ? static_cast<double>(r.total()) / (seq_ms * 1e3) : 0.0;
      j["hit_pixels"] = seq_counts.hit_pixels;
      j["rays"] = {{"primary", r.primary},
                   {"shadow", r.shadow},
                   {"reflection", r.reflection},
                   {"refraction", r.refraction}};
      j["max_bounces"] = s.frames[0].frame.max_bounces;
      j["min_weight"] = s.frames[0].frame.min_weight;
      j["accuracy"] = api::detail::accuracy_json(d.run.prepared.info.features, s.frames[0].frame);
    } else {
      api::detail::record_image_stats(d, s.views[0], s.frames[0], times, image.counts);
    }
    j["ranks"] = job.size();
    j["rank_pixels"] = rank_pixels;
    j["rank_bands"] = rank_bands;
    j["rank_render_ms"] = rank_render_ms;
    j["rank_comm_ms"] = rank_comm_ms;
    j["rank_backends"] = backends;
    j["rank_hosts"] = hosts;
    j["rank_build_ms"] = build_ms;
    j["band_rows"] = band_rows;
    j["bands"] = bands.size();
    if (!sequence) {
      s.outputs.stage("-o", encode_png_rgb8(a.output, image.rgb, width, height));
      if (with_hits) s.outputs.stage("--hits", encode_hits(a.hits, image.hits, width, height));
    }
    if (!a.stats_json.empty()) s.outputs.stage("--stats-json", j.dump(2) + "\n");
    s.outputs.commit();
    const std::string what =
        sequence
            ? fmt::format("{} frames of {}x{} in {:.1f} ms ({:.2f} frames/s)", s.views.size(),
                          width, height, times.frame_ms.back(), j["frames_per_s"].get<double>())
            : fmt::format(
                  "{}x{}, frame ms over {} frame{}: min {:.2f}, median {:.2f}, max "
                  "{:.2f}",
                  width, height, runs, runs == 1 ? "" : "s", j["frame_ms"]["min"].get<double>(),
                  j["frame_ms"]["median"].get<double>(), j["frame_ms"]["max"].get<double>());
    std::printf(
        "%s: %s on %d rank%s (%s/%s/%s, %u-row bands); %.2f Mrays/s; wrote %s\n",
        s.scene->data().scene.source.c_str(), what.c_str(), job.size(), job.size() == 1 ? "" : "s",
        s.renderer->backend().c_str(), s.renderer->layout().c_str(),
        s.renderer->traversal().c_str(), band_rows, j["mrays"].get<double>(),
        sequence ? (s.png_names->name(0) +
                    (s.views.size() > 1 ? " .. " + s.png_names->name(s.views.size() - 1) : ""))
                       .c_str()
                 : a.output.c_str());
    return 0;
  });
}

}  // namespace octrace::cli
