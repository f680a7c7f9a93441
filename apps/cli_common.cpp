#include "cli_common.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "octrace/accuracy.h"
#include "octrace/error.h"
#include "octrace/feature_mask.h"
#include "octrace/file_io.h"
#include "octrace/scenes.h"
#include "progress.h"

namespace octrace::cli {

void add_scene_options(CLI::App& app, SceneOptions& o, bool with_backend) {
  app.add_option("SCENE", o.scene,
                 "JSON scene, .obj or .ply file, or builtin:default | builtin:points:N[:seed] | "
                 "builtin:sphere[:subdiv] | builtin:boxes | builtin:room")
      ->capture_default_str();
  app.add_option("--layout", o.layout, "exhaustive | linear | hash | sparse")
      ->capture_default_str();
  app.add_option("--traversal", o.traversal, "bfs | ordered (sparse: ordered only)")
      ->capture_default_str();
  app.add_option("--max-depth", o.max_depth, "octree depth limit (root 0)")->capture_default_str();
  app.add_option("--max-prims-per-leaf", o.max_prims_per_leaf, "split nodes with more primitives")
      ->capture_default_str();
  app.add_option("--max-layout-mb", o.max_layout_mb, "refuse layouts larger than this")
      ->capture_default_str();
  app.add_option("--max-memory-mb", o.max_memory_mb,
                 "memory budget checked before large allocations (scenes, images, rays); "
                 "default: half the physical memory");
  app.add_option("--normals", o.normals,
                 "shading normals: file (the scene's own, else flat) | computed (area-weighted "
                 "vertex normals) | flat (geometric normals only)")
      ->capture_default_str();
  app.add_option("--features", o.features,
                 "effects to simulate: auto (what the scene calls for) | all | a comma-separated "
                 "list of triangles, spheres, shadows, reflection, refraction, specular")
      ->capture_default_str();
  app.add_option("--triangle", o.triangle,
                 "ray-triangle test: watertight (Woop et al.) | mt (Moller-Trumbore; may crack)")
      ->capture_default_str();
  app.add_option("--sphere", o.sphere,
                 "ray-sphere test: robust (Ray Tracing Gems ch. 7) | quadratic (textbook)")
      ->capture_default_str();
  app.add_option("--box", o.box,
                 "octree cell test: robust (far distance widened by 1+2 gamma3) | plain")
      ->capture_default_str();
  if (with_backend) {
    app.add_option("--backend", o.backend, "tbb | opencl | cuda | auto")->capture_default_str();
    app.add_option("--device", o.device, "OpenCL/CUDA device: index or name substring");
    app.add_option("--block", o.block, "CUDA block / TBB tile size, e.g. --block 8,8")
        ->delimiter(',')
        ->expected(2);
  }
}

void add_view_options(CLI::App& app, ViewOptions& o) {
  app.add_option("--width", o.width, "image width")->capture_default_str();
  app.add_option("--height", o.height, "image height")->capture_default_str();
  app.add_option("--eye", o.eye, "camera position x,y,z");
  app.add_option("--target", o.target, "point looked at x,y,z");
  app.add_option("--up", o.up, "up vector x,y,z");
  app.add_option("--fov", o.fov, "vertical field of view in degrees");
  app.add_option("--max-bounces", o.max_bounces,
                 "secondary ray generations after the primary hit (docs/shading.md)")
      ->capture_default_str();
  app.add_option("--spp", o.spp,
                 "samples per pixel: 1 is the pixel centre, more are stratified jitter")
      ->capture_default_str();
  app.add_option("--offset", o.offset,
                 "secondary-ray origins: error-bound | epsilon[:E] (tmin E, default 1e-3) | none")
      ->capture_default_str();
}

namespace {
// A size in MiB as bytes; OptionError unless it is positive and at most 2^30 MiB (1 PiB), so that
// the product cannot wrap around.
std::uint64_t megabytes(const char* option, double mb) {
  constexpr double kMaxMb = 1073741824.0;
  if (!(mb > 0.0)) throw OptionError(option, fmt::format("{} is not a positive size", mb));
  if (!(mb <= kMaxMb))
    throw OptionError(
        option, fmt::format("{} is above the largest size accepted, {:.0f} (1 PiB)", mb, kMaxMb));
  return std::max<std::uint64_t>(1, static_cast<std::uint64_t>(mb * 1024.0 * 1024.0));
}
}  // namespace

void apply_memory_budget(const SceneOptions& o) {
  set_memory_budget(o.max_memory_mb ? megabytes("--max-memory-mb", *o.max_memory_mb)
                                    : default_memory_budget());
}

std::vector<std::string> scene_input_paths(const SceneOptions& o) {
  if (o.scene.rfind("builtin:", 0) == 0) return {};
  return {o.scene};
}

void check_device_option(const SceneOptions& o, const std::string& backend) {
  if (!o.device.empty() && backend == "tbb")
    throw OptionError("--device", fmt::format("'{}' selects a device, but the tbb backend runs on "
                                              "the host CPU and has none; --device applies to "
                                              "--backend opencl and cuda",
                                              o.device));
}

void require_image_memory(const ViewOptions& v, std::uint64_t bytes_per_pixel) {
  // The size limits of make_frame first, so that an impossible size is named as an option.
  if (v.width == 0 || v.height == 0) return;  // make_frame reports it
  const std::uint64_t pixels = static_cast<std::uint64_t>(v.width) * v.height;
  require_memory(fmt::format("a {}x{} image ({} pixels at {} bytes each)", v.width, v.height,
                             pixels, bytes_per_pixel),
                 pixels * bytes_per_pixel);
}

Scene load_scene_with_progress(const SceneOptions& o) {
  const std::optional<NormalMode> normals = parse_normal_mode(o.normals);
  if (!normals)
    throw OptionError("--normals", fmt::format("'{}' is not file, computed or flat", o.normals));
  Progress p("loading " + o.scene);
  Scene scene = load_scene(o.scene);
  apply_normal_mode(scene, *normals);
  return scene;
}

PipelineOptions pipeline_options(const SceneOptions& o, const Scene& scene) {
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

nlohmann::json accuracy_json(std::uint32_t features, const OctFrame& frame) {
  const AccuracyOptions a = accuracy_from_bits(features);
  return {{"triangle", triangle_test_name(a.triangle)},
          {"sphere", sphere_test_name(a.sphere)},
          {"box", box_test_name(a.box)},
          {"offset", offset_name(OffsetOptions{frame.offset_mode, frame.offset_epsilon})},
          {"spp", frame.spp}};
}

BackendOptions backend_options(const SceneOptions& o) {
  BackendOptions b;
  b.device = o.device;
  b.block_x = o.block.at(0);
  b.block_y = o.block.at(1);
  return b;
}

namespace {
glm::vec3 parse_vec3(const std::string& option, const std::string& text) {
  glm::vec3 v;
  std::size_t pos = 0;
  for (int i = 0; i < 3; ++i) {
    const std::size_t end = text.find(',', pos);
    const std::string part =
        text.substr(pos, end == std::string::npos ? std::string::npos : end - pos);
    std::size_t used = 0;
    try {
      v[i] = std::stof(part, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (part.empty() || used != part.size() || !std::isfinite(v[i]) ||
        (i < 2) == (end == std::string::npos))
      throw OptionError(option, fmt::format("'{}' is not three finite numbers x,y,z", text));
    pos = end + 1;
  }
  return v;
}
}  // namespace

Camera resolve_camera(const Scene& scene, const ViewOptions& v) {
  Camera c = scene.camera ? *scene.camera : default_camera_for(scene.bounds());
  // A camera framed from the scene's bounds overflows for coordinates near the float limit; that
  // is the scene's fault, not of the --eye, --target and --up the user may never have given.
  auto finite = [](const glm::vec3& x) {
    return std::isfinite(x.x) && std::isfinite(x.y) && std::isfinite(x.z);
  };
  if ((v.eye.empty() && !finite(c.eye)) || (v.target.empty() && !finite(c.target))) {
    const Bounds b = scene.bounds();
    throw InputError(scene.source, 0,
                     fmt::format("the scene's extent ({}, {}, {}) to ({}, {}, {}) is too large "
                                 "for a float camera to frame; give --eye and --target, or scale "
                                 "the scene down",
                                 b.lo.x, b.lo.y, b.lo.z, b.hi.x, b.hi.y, b.hi.z));
  }
  if (!v.eye.empty()) c.eye = parse_vec3("--eye", v.eye);
  if (!v.target.empty()) c.target = parse_vec3("--target", v.target);
  if (!v.up.empty()) c.up = parse_vec3("--up", v.up);
  if (v.fov) c.fov_deg = *v.fov;
  return c;
}

FrameParams make_camera_frame(const Scene& scene, const Camera& camera,
                              const std::vector<PointLight>& lights, const ViewOptions& v) {
  if (v.max_bounces > OCT_MAX_BOUNCES_LIMIT)
    throw OptionError("--max-bounces", fmt::format("{} is above the kernel's limit of {}",
                                                   v.max_bounces, OCT_MAX_BOUNCES_LIMIT));
  check_spp(v.spp);
  const OffsetOptions offset = parse_offset(v.offset);
  FrameParams f = make_frame(camera, lights, scene.background, v.width, v.height);
  f.frame.max_bounces = v.max_bounces;
  apply_frame_accuracy(f.frame, offset, v.spp);
  return f;
}

FrameParams make_view_frame(const Scene& scene, const ViewOptions& v) {
  return make_camera_frame(scene, resolve_camera(scene, v), scene.lights, v);
}

}  // namespace octrace::cli
