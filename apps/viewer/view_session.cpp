// The viewer's window-free rendering state (view_session.h).
#include "view_session.h"

#include <chrono>

#include "octrace/pipeline.h"
#include "octrace/registry.h"

namespace octrace::view {

bool same_pipeline(const cli::SceneOptions& a, const cli::SceneOptions& b) {
  return a.layout == b.layout && a.traversal == b.traversal && a.max_depth == b.max_depth &&
         a.max_prims_per_leaf == b.max_prims_per_leaf && a.max_layout_mb == b.max_layout_mb &&
         a.features == b.features && a.triangle == b.triangle && a.sphere == b.sphere &&
         a.box == b.box;
}

namespace {
bool same_backend(const cli::SceneOptions& a, const cli::SceneOptions& b) {
  return a.backend == b.backend && a.device == b.device && a.block == b.block;
}
}  // namespace

ViewSession::ViewSession(const cli::SceneOptions& so, const cli::ViewOptions& vo)
    : scene_(cli::load_scene_with_progress(so)) {
  camera = cli::resolve_camera(scene_, vo);
  lights = scene_.lights;
  cli::SceneOptions none = so;
  none.backend.clear();  // forces the first configure to create the backend and build
  so_ = none;
  configure(so, vo);
}

ViewSession::~ViewSession() {
  device_.reset();  // before its backend
  backend_.reset();
}

void ViewSession::configure(const cli::SceneOptions& so, const cli::ViewOptions& vo) {
  // Everything is checked and built into locals first, so a failure changes nothing.
  cli::make_camera_frame(scene_, camera, lights, vo);  // the frame options (--spp, --offset, ...)
  const bool new_backend = !backend_ || !same_backend(so, so_);
  const bool rebuild = new_backend || !same_pipeline(so, so_);
  if (!rebuild) {
    so_ = so;
    vo_ = vo;
    return;
  }
  std::unique_ptr<Backend> backend;
  if (new_backend) {
    backend = create_backend(so.backend, cli::backend_options(so));
    cli::check_device_option(so, backend->name());
  }
  const PreparedRun run = prepare_run(scene_, cli::pipeline_options(so, scene_));
  Backend& target = new_backend ? *backend : *backend_;
  std::unique_ptr<DeviceScene> device = target.upload(run.prepared);
  device_.reset();
  if (new_backend) {
    backend_ = std::move(backend);
    backend_name_ = backend_->name();
  }
  device_ = std::move(device);
  octree_bytes_ = run.prepared.layout_stats.bytes;
  octree_nodes_ = run.prepared.layout_stats.nodes;
  build_ms_ = run.build_ms;
  so_ = so;
  vo_ = vo;
}

FrameReport ViewSession::render(std::uint32_t width, std::uint32_t height,
                                std::vector<OctPixel>& pixels) {
  cli::ViewOptions v = vo_;
  v.width = width;
  v.height = height;
  const FrameParams frame = cli::make_camera_frame(scene_, camera, lights, v);
  const auto t0 = std::chrono::steady_clock::now();
  backend_->render(*device_, frame, pixels);
  FrameReport r;
  r.frame_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  r.rays = count_rays(pixels);
  r.mrays = r.frame_ms > 0 ? static_cast<double>(r.rays.total()) / (r.frame_ms * 1e3) : 0.0;
  return r;
}

std::string ViewSession::device_description() const { return backend_->device_description(); }
std::string ViewSession::kernel_variant() const { return device_->variant; }

}  // namespace octrace::view
