// The library API of octrace/octrace.h over the host pipeline (prepare_run), the backend registry
// and the scene loaders; api_detail.h's steps are shared with the command line tool.
#include <fmt/format.h>

#include <chrono>
#include <cmath>

#include "api_detail.h"
#include "octrace/accuracy.h"
#include "octrace/feature_mask.h"
#include "octrace/file_io.h"
#include "octrace/frame_timing.h"
#include "octrace/image_io.h"
#include "octrace/scenes.h"

#ifndef OCTRACE_VERSION
#error "OCTRACE_VERSION must be defined by the build"
#endif

namespace octrace::api {

namespace detail {

std::uint64_t megabytes(const char* option, double mb) {
  constexpr double kMaxMb = 1073741824.0;
  if (!(mb > 0.0)) throw OptionError(option, fmt::format("{} is not a positive size", mb));
  if (!(mb <= kMaxMb))
    throw OptionError(
        option, fmt::format("{} is above the largest size accepted, {:.0f} (1 PiB)", mb, kMaxMb));
  return std::max<std::uint64_t>(1, static_cast<std::uint64_t>(mb * 1024.0 * 1024.0));
}

namespace {
glm::vec3 vec3(const std::array<float, 3>& a) { return {a[0], a[1], a[2]}; }

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

PipelineOptions pipeline_options(const Settings& o, const octrace::Scene& scene) {
  PipelineOptions p;
  p.features = parse_features(o.features, scene.features());
  p.layout = parse_layout(o.layout);
  p.traversal = parse_traversal(o.traversal);
  p.accuracy = parse_accuracy(o.triangle, o.sphere, o.box);
  p.octree.max_depth = o.max_depth;
  p.octree.max_prims_per_leaf = o.max_prims_per_leaf;
  p.limits.max_bytes = megabytes("--max-layout-mb", o.max_layout_mb);
  return p;
}

BackendOptions backend_options(const Settings& s) {
  BackendOptions b;
  b.device = s.device;
  b.block_x = s.block_x;
  b.block_y = s.block_y;
  return b;
}

void check_device_option(const std::string& device, const std::string& backend) {
  if (!device.empty() && backend == "tbb")
    throw OptionError("--device", fmt::format("'{}' selects a device, but the tbb backend runs on "
                                              "the host CPU and has none; --device applies to "
                                              "--backend opencl and cuda",
                                              device));
}

Camera resolve_camera(const octrace::Scene& scene, const View& v) {
  Camera c = scene.camera ? *scene.camera : default_camera_for(scene.bounds());
  // A camera framed from the scene's bounds overflows for coordinates near the float limit; that
  // is the scene's fault, not of the --eye, --target and --up the user may never have given.
  auto finite = [](const glm::vec3& x) {
    return std::isfinite(x.x) && std::isfinite(x.y) && std::isfinite(x.z);
  };
  if ((!v.eye && !finite(c.eye)) || (!v.target && !finite(c.target))) {
    const Bounds b = scene.bounds();
    throw InputError(scene.source, 0,
                     fmt::format("the scene's extent ({}, {}, {}) to ({}, {}, {}) is too large "
                                 "for a float camera to frame; give --eye and --target, or scale "
                                 "the scene down",
                                 b.lo.x, b.lo.y, b.lo.z, b.hi.x, b.hi.y, b.hi.z));
  }
  const auto set = [](const char* option, const std::optional<std::array<float, 3>>& a,
                      glm::vec3& out) {
    if (!a) return;
    for (float x : *a)
      if (!std::isfinite(x))
        throw OptionError(option, fmt::format("({}, {}, {}) is not three finite numbers x,y,z",
                                              (*a)[0], (*a)[1], (*a)[2]));
    out = vec3(*a);
  };
  set("--eye", v.eye, c.eye);
  set("--target", v.target, c.target);
  set("--up", v.up, c.up);
  if (v.fov) c.fov_deg = *v.fov;
  return c;
}

FrameParams make_view_frame(const octrace::Scene& scene, const View& v) {
  if (v.max_bounces > OCT_MAX_BOUNCES_LIMIT)
    throw OptionError("--max-bounces", fmt::format("{} is above the kernel's limit of {}",
                                                   v.max_bounces, OCT_MAX_BOUNCES_LIMIT));
  check_spp(v.spp);
  const OffsetOptions offset = parse_offset(v.offset);
  std::vector<PointLight> lights = scene.lights;
  if (v.lights) {
    lights.clear();
    for (const Light& l : *v.lights) {
      for (float x : l.position)
        if (!std::isfinite(x)) throw OptionError("lights", "a light position is not finite");
      for (float x : l.color)
        if (!std::isfinite(x) || x < 0.0f)
          throw OptionError("lights", "a light colour is not finite and non-negative");
      lights.push_back(PointLight{vec3(l.position), vec3(l.color)});
    }
  }
  FrameParams f = make_frame(resolve_camera(scene, v), lights, scene.background, v.width, v.height);
  f.frame.max_bounces = v.max_bounces;
  apply_frame_accuracy(f.frame, offset, v.spp);
  if (v.first_row != 0 || v.row_count != 0) {
    const std::uint64_t rows = v.row_count != 0         ? v.row_count
                               : v.first_row < v.height ? v.height - v.first_row
                                                        : 0;
    if (v.first_row >= v.height || rows > v.height - v.first_row)
      throw OptionError("first_row/row_count",
                        fmt::format("rows {} to {} are not inside the {} rows of the image",
                                    v.first_row, v.first_row + rows, v.height));
    f = frame_band(f, v.first_row, static_cast<std::uint32_t>(rows));
  }
  return f;
}

nlohmann::json accuracy_json(std::uint32_t features, const OctFrame& frame) {
  const AccuracyOptions a = accuracy_from_bits(features);
  return {{"triangle", triangle_test_name(a.triangle)},
          {"sphere", sphere_test_name(a.sphere)},
          {"box", box_test_name(a.box)},
          {"offset", offset_name(OffsetOptions{frame.offset_mode, frame.offset_epsilon})},
          {"spp", frame.spp}};
}

OctRay checked_ray(const float* v, std::size_t i) {
  int bad = 0;
  const std::string problem = ray_value_problem(v, i, bad);
  if (!problem.empty()) throw Error("rays: " + problem);
  OctRay r;
  r.org_tmin = float4{v[0], v[1], v[2], v[6]};
  r.dir_tmax = float4{v[3], v[4], v[5], v[7]};
  return r;
}

namespace {
// The fields of --stats-json that the build alone determines.
void build_stats(RendererData& d) {
  nlohmann::json& j = d.stats;
  const auto& st = d.run.prepared.layout_stats;
  j["scene"] = d.scene.spec();
  j["backend"] = d.backend->name();
  j["device"] = d.backend->device_description();
  j["layout"] = layout_name(d.popts.layout);
  j["traversal"] = traversal_name(d.popts.traversal);
  j["build_ms"] = d.run.build_ms;
  j["build"] = {{"octree_ms", d.run.octree_ms},
                {"layout_ms", d.run.layout_ms},
                {"threads", d.run.build_threads}};
  j["upload_ms"] = d.upload_ms;
  j["octree"] = {{"nodes", st.nodes},         {"used_nodes", st.used_nodes},
                 {"leaves", st.leaves},       {"empty_leaves", st.empty_leaves},
                 {"internal", st.internal},   {"depth", st.depth},
                 {"leaf_refs", st.leaf_refs}, {"bytes", st.bytes}};
  // The sparse layout's leaf corners, a copy of the triangles' corners apart from the layout's
  // bytes (core/kernel/octree/sparse/format.h); 0 where the scene has none.
  const OctSceneInfo& info = d.run.prepared.info;
  j["octree"]["leaf_corner_bytes"] = (info.sparse.flags & OCT_SPARSE_LEAF_CORNERS) != 0u
                                         ? sparse_corner_bytes(info.sparse.prim_refs)
                                         : 0u;
  j["primitives"] = d.scene.primitive_count();
  // The names are for people and scripts; the mask is the kernel's own view of the same bits.
  j["features"] = feature_names(d.run.prepared.info.features);
  j["features_mask"] = d.run.prepared.info.features;
  j["kernel_variant"] = d.device_scene->variant;
}
}  // namespace

const std::vector<OctPixel>& render_pixels(RendererData& d, const View& view, int frames,
                                           bool warm_up, const std::function<void(int)>& after) {
  if (frames < 1) throw OptionError("--frames", fmt::format("{} is not a positive count", frames));
  const std::lock_guard<std::mutex> lock(d.busy);
  const FrameParams frame = make_view_frame(d.scene.data().scene, view);
  require_memory(fmt::format("a {}x{} image", view.width, frame.frame.row_count),
                 static_cast<std::uint64_t>(view.width) * frame.frame.row_count * sizeof(OctPixel));
  if (warm_up) d.backend->render(*d.device_scene, frame, d.pixels);  // not timed
  const FrameTimes times = time_frames(*d.backend, *d.device_scene, frame, frames, d.pixels, after);
  record_image_stats(d, view, frame, times, count_image(d.pixels.data(), d.pixels.size()));
  return d.pixels;
}

bool renders_display_to_device(const RendererData& d) {
  return d.backend->renders_display_to_device();
}

DisplayFrame render_display(RendererData& d, const View& view, void* device_rgba,
                            std::size_t bytes) {
  const std::lock_guard<std::mutex> lock(d.busy);
  const FrameParams frame = make_view_frame(d.scene.data().scene, view);
  DisplayFrame out;
  out.timings = d.backend->render_display(*d.device_scene, frame, device_rgba, bytes, out.rays);
  return out;
}

void ImageCounts::add(const OctPixel& px) {
  ++pixels;
  rays.primary += px.rays_primary;
  rays.shadow += px.rays_shadow;
  rays.reflection += px.rays_reflection;
  rays.refraction += px.rays_refraction;
  hit_pixels += px.hit.prim >= 0;
  prims_tested += px.prims_tested;
  overflows += (px.hit.flags & OCT_PIXEL_QUEUE_OVERFLOW) != 0;
  nodes_visited += px.hit.nodes_visited;
}

ImageCounts& ImageCounts::operator+=(const ImageCounts& o) {
  rays += o.rays;
  pixels += o.pixels;
  hit_pixels += o.hit_pixels;
  nodes_visited += o.nodes_visited;
  prims_tested += o.prims_tested;
  overflows += o.overflows;
  return *this;
}

ImageCounts count_image(const OctPixel* px, std::size_t n) {
  ImageCounts c;
  for (std::size_t i = 0; i < n; ++i) c.add(px[i]);
  return c;
}

void record_image_stats(RendererData& d, const View& view, const FrameParams& frame,
                        const FrameTimes& times, const ImageCounts& c) {
  const int frames = static_cast<int>(times.frame_ms.size());
  const RayCounts& rays = c.rays;
  d.overflows = c.overflows;
  const TimeSummary fs = summarize_times(times.frame_ms), ks = summarize_times(times.kernel_ms);
  nlohmann::json& j = d.stats;
  j["width"] = view.width;
  j["height"] = view.height;
  if (frame.frame.row_count != frame.frame.height)
    j["rows"] = {{"first", frame.frame.first_row}, {"count", frame.frame.row_count}};
  else
    j.erase("rows");
  j["frames"] = frames;
  j["frame_ms"] = {{"min", fs.min}, {"median", fs.median}, {"max", fs.max}};
  j["kernel_ms"] = {{"min", ks.min}, {"median", ks.median}, {"max", ks.max}};
  j["mrays"] = fs.median > 0 ? static_cast<double>(rays.total()) / (fs.median * 1e3) : 0.0;
  j["hit_pixels"] = c.hit_pixels;
  j["rays"] = {{"primary", rays.primary},
               {"shadow", rays.shadow},
               {"reflection", rays.reflection},
               {"refraction", rays.refraction}};
  j["max_bounces"] = frame.frame.max_bounces;
  j["min_weight"] = frame.frame.min_weight;
  j["accuracy"] = accuracy_json(d.run.prepared.info.features, frame.frame);
  j["queue_overflows"] = c.overflows;
  // Per primary ray: tree nodes read and primitive tests.
  const double n = static_cast<double>(c.pixels);
  j["nodes_visited_per_ray"] = c.pixels == 0 ? 0.0 : static_cast<double>(c.nodes_visited) / n;
  j["prims_tested_per_ray"] = c.pixels == 0 ? 0.0 : static_cast<double>(c.prims_tested) / n;
}

}  // namespace detail

Scene Scene::load(const std::string& spec, const std::string& normals) {
  const std::optional<NormalMode> mode = parse_normal_mode(normals);
  if (!mode)
    throw OptionError("--normals", fmt::format("'{}' is not file, computed or flat", normals));
  auto d = std::make_shared<detail::SceneData>();
  d->spec = spec;
  d->scene = octrace::load_scene(spec);
  apply_normal_mode(d->scene, *mode);
  return Scene(std::move(d));
}

const std::string& Scene::spec() const { return d_->spec; }
std::size_t Scene::primitive_count() const { return d_->scene.prim_count(); }
std::size_t Scene::triangle_count() const { return d_->scene.triangles.size(); }
std::vector<std::string> Scene::input_files() const { return d_->scene.input_files; }
std::vector<std::string> Scene::features() const { return feature_names(d_->scene.features()); }

Renderer::Renderer(const Scene& scene, const Settings& settings)
    : d_(std::make_unique<detail::RendererData>(scene)) {
  detail::RendererData& d = *d_;
  const octrace::Scene& s = scene.data().scene;
  d.popts = detail::pipeline_options(settings, s);
  d.backend = create_backend(settings.backend, detail::backend_options(settings));
  detail::check_device_option(settings.device, d.backend->name());
  d.popts.leaf_corners = d.backend->reads_leaf_corners();
  d.run = prepare_run(s, d.popts);
  const auto t_up = std::chrono::steady_clock::now();
  // The buffers are not needed here again (stats read only info and layout_stats), so a backend
  // that can keep them takes them (Backend::adopt).
  d.device_scene = d.backend->adopt(std::move(d.run.prepared));
  d.upload_ms = detail::ms_since(t_up);
  detail::build_stats(d);
}

Renderer::~Renderer() = default;
Renderer::Renderer(Renderer&&) noexcept = default;
Renderer& Renderer::operator=(Renderer&&) noexcept = default;

std::string Renderer::backend() const { return d_->backend->name(); }
std::string Renderer::device() const { return d_->backend->device_description(); }
std::string Renderer::layout() const { return layout_name(d_->popts.layout); }
std::string Renderer::traversal() const { return traversal_name(d_->popts.traversal); }

Image Renderer::render(const View& view, int frames, bool warm_up,
                       const std::function<void(int)>& after_frame) {
  const std::vector<OctPixel>& px = detail::render_pixels(*d_, view, frames, warm_up, after_frame);
  Image img;
  img.width = view.width;
  img.height = view.width > 0 ? static_cast<unsigned>(px.size() / view.width) : 0;
  img.first_row = view.first_row;
  img.rgb.resize(px.size() * 3);
  img.hits.resize(px.size());
  for (std::size_t i = 0; i < px.size(); ++i) {
    img.rgb[3 * i + 0] = px[i].color.x;
    img.rgb[3 * i + 1] = px[i].color.y;
    img.rgb[3 * i + 2] = px[i].color.z;
    img.hits[i] = Hit{px[i].hit.prim, px[i].hit.t, px[i].hit.nodes_visited, px[i].hit.flags};
  }
  return img;
}

void Renderer::trace(const float* rays8, std::size_t n, Hit* out) {
  require_memory(fmt::format("the hits of {} rays", n), n * (sizeof(OctRay) + sizeof(OctHit)));
  std::vector<OctRay> rays(n);
  for (std::size_t i = 0; i < n; ++i) rays[i] = detail::checked_ray(rays8 + 8 * i, i);
  std::vector<OctHit> hits;
  const std::lock_guard<std::mutex> lock(d_->busy);
  d_->backend->trace(*d_->device_scene, rays, hits);
  for (std::size_t i = 0; i < n; ++i)
    out[i] = Hit{hits[i].prim, hits[i].t, hits[i].nodes_visited, hits[i].flags};
}

std::vector<Hit> Renderer::trace(const std::vector<Ray>& rays) {
  static_assert(sizeof(Ray) == 8 * sizeof(float), "Ray is 8 packed floats");
  std::vector<Hit> hits(rays.size());
  trace(reinterpret_cast<const float*>(rays.data()), rays.size(), hits.data());
  return hits;
}

std::string Renderer::stats_json() const {
  const std::lock_guard<std::mutex> lock(d_->busy);
  return d_->stats.dump(2) + "\n";
}
std::uint64_t Renderer::queue_overflows() const { return d_->overflows; }

void check_view(const Scene& scene, const View& view) {
  (void)detail::make_view_frame(scene.data().scene, view);
}

View resolved_view(const Scene& scene, const View& view) {
  const octrace::Scene& sc = scene.data().scene;
  const Camera c = detail::resolve_camera(sc, view);
  View out = view;
  out.eye = std::array<float, 3>{c.eye.x, c.eye.y, c.eye.z};
  out.target = std::array<float, 3>{c.target.x, c.target.y, c.target.z};
  out.up = std::array<float, 3>{c.up.x, c.up.y, c.up.z};
  out.fov = c.fov_deg;
  if (!out.lights) {
    out.lights.emplace();
    for (const PointLight& l : sc.lights)
      out.lights->push_back(
          Light{{l.position.x, l.position.y, l.position.z}, {l.color.x, l.color.y, l.color.z}});
  }
  return out;
}

std::vector<BackendInfo> backends(const std::string& device) {
  BackendOptions o;
  o.device = device;
  std::vector<BackendInfo> out;
  for (const BackendStatus& s : backend_statuses(o))
    out.push_back(BackendInfo{s.name, s.compiled, s.usable, s.detail});
  return out;
}

std::string version() { return OCTRACE_VERSION; }

}  // namespace octrace::api
