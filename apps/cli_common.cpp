#include "cli_common.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "api_detail.h"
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

void apply_memory_budget(const SceneOptions& o) {
  set_memory_budget(o.max_memory_mb ? api::detail::megabytes("--max-memory-mb", *o.max_memory_mb)
                                    : default_memory_budget());
}

std::vector<std::string> scene_input_paths(const SceneOptions& o) {
  if (o.scene.rfind("builtin:", 0) == 0) return {};
  return {o.scene};
}

void require_image_memory(const ViewOptions& v, std::uint64_t bytes_per_pixel) {
  // The size limits of make_frame first, so that an impossible size is named as an option.
  if (v.width == 0 || v.height == 0) return;  // make_frame reports it
  const std::uint64_t pixels = static_cast<std::uint64_t>(v.width) * v.height;
  require_memory(fmt::format("a {}x{} image ({} pixels at {} bytes each)", v.width, v.height,
                             pixels, bytes_per_pixel),
                 pixels * bytes_per_pixel);
}

api::Settings to_settings(const SceneOptions& o) {
  api::Settings s;
  s.backend = o.backend;
  s.device = o.device;
  s.block_x = o.block.at(0);
  s.block_y = o.block.at(1);
  s.layout = o.layout;
  s.traversal = o.traversal;
  s.max_depth = o.max_depth;
  s.max_prims_per_leaf = o.max_prims_per_leaf;
  s.max_layout_mb = o.max_layout_mb;
  s.features = o.features;
  s.triangle = o.triangle;
  s.sphere = o.sphere;
  s.box = o.box;
  return s;
}

namespace {
std::array<float, 3> parse_vec3(const std::string& option, const std::string& text) {
  std::array<float, 3> v{};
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

api::View to_view(const ViewOptions& v) {
  api::View out;
  out.width = v.width;
  out.height = v.height;
  if (!v.eye.empty()) out.eye = parse_vec3("--eye", v.eye);
  if (!v.target.empty()) out.target = parse_vec3("--target", v.target);
  if (!v.up.empty()) out.up = parse_vec3("--up", v.up);
  out.fov = v.fov;
  out.max_bounces = v.max_bounces;
  out.spp = v.spp;
  out.offset = v.offset;
  return out;
}

api::Scene load_scene_with_progress(const SceneOptions& o) {
  Progress p("loading " + o.scene);
  return api::Scene::load(o.scene, o.normals);
}

PipelineOptions pipeline_options(const SceneOptions& o, const Scene& scene) {
  return api::detail::pipeline_options(to_settings(o), scene);
}

BackendOptions backend_options(const SceneOptions& o) {
  return api::detail::backend_options(to_settings(o));
}

FrameParams make_view_frame(const Scene& scene, const ViewOptions& v) {
  return api::detail::make_view_frame(scene, to_view(v));
}

}  // namespace octrace::cli
