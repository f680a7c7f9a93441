// The viewer's window-free rendering state (view_session.h), on the library API.
#include "view_session.h"

#include <chrono>

#include "api_detail.h"

namespace octrace::view {

bool same_renderer(const cli::SceneOptions& a, const cli::SceneOptions& b) {
  return a.backend == b.backend && a.device == b.device && a.block == b.block &&
         a.layout == b.layout && a.traversal == b.traversal && a.max_depth == b.max_depth &&
         a.max_prims_per_leaf == b.max_prims_per_leaf && a.max_layout_mb == b.max_layout_mb &&
         a.features == b.features && a.triangle == b.triangle && a.sphere == b.sphere &&
         a.box == b.box;
}

namespace {
glm::vec3 vec(const std::optional<std::array<float, 3>>& a) { return {(*a)[0], (*a)[1], (*a)[2]}; }
std::array<float, 3> arr(const glm::vec3& v) { return {v.x, v.y, v.z}; }
}  // namespace

ViewSession::ViewSession(const cli::SceneOptions& so, const cli::ViewOptions& vo)
    : scene_(cli::load_scene_with_progress(so)), so_(so), vo_(vo) {
  const api::View v = api::resolved_view(scene_, cli::to_view(vo));
  camera.eye = vec(v.eye);
  camera.target = vec(v.target);
  camera.up = vec(v.up);
  camera.fov_deg = *v.fov;
  lights = *v.lights;
  api::check_view(scene_, view(vo.width, vo.height, vo));
  renderer_ = std::make_unique<api::Renderer>(scene_, cli::to_settings(so));
}

api::View ViewSession::view(std::uint32_t width, std::uint32_t height,
                            const cli::ViewOptions& vo) const {
  cli::ViewOptions sized = vo;
  sized.width = width;
  sized.height = height;
  sized.eye.clear();  // the session's camera replaces the options' camera
  sized.target.clear();
  sized.up.clear();
  api::View v = cli::to_view(sized);
  v.eye = arr(camera.eye);
  v.target = arr(camera.target);
  v.up = arr(camera.up);
  v.fov = camera.fov_deg;
  v.lights = lights;
  return v;
}

void ViewSession::configure(const cli::SceneOptions& so, const cli::ViewOptions& vo) {
  // Everything is checked and built into locals first, so a failure changes nothing.
  api::check_view(scene_, view(vo.width, vo.height, vo));
  if (!same_renderer(so, so_)) {
    auto renderer = std::make_unique<api::Renderer>(scene_, cli::to_settings(so));
    renderer_ = std::move(renderer);
  }
  so_ = so;
  vo_ = vo;
}

FrameReport ViewSession::render(std::uint32_t width, std::uint32_t height,
                                std::vector<OctPixel>& pixels) {
  const auto t0 = std::chrono::steady_clock::now();
  pixels = api::detail::render_pixels(renderer_->data(), view(width, height, vo_), 1, false, {});
  FrameReport r;
  r.frame_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  r.rays = count_rays(pixels);
  r.mrays = r.frame_ms > 0 ? static_cast<double>(r.rays.total()) / (r.frame_ms * 1e3) : 0.0;
  return r;
}

bool ViewSession::renders_display_to_device() const {
  return api::detail::renders_display_to_device(renderer_->data());
}

FrameReport ViewSession::render_display(std::uint32_t width, std::uint32_t height,
                                        void* device_rgba, std::size_t bytes) {
  const auto t0 = std::chrono::steady_clock::now();
  const api::detail::DisplayFrame d =
      api::detail::render_display(renderer_->data(), view(width, height, vo_), device_rgba, bytes);
  FrameReport r;
  r.frame_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  r.rays = d.rays;
  r.mrays = r.frame_ms > 0 ? static_cast<double>(r.rays.total()) / (r.frame_ms * 1e3) : 0.0;
  return r;
}

std::string DisplayChoice::describe() const {
  if (path == DisplayPath::cuda_gl_interop)
    return "cuda-gl interop (the pixel buffer is mapped into CUDA; the frame stays on the GPU)";
  return "host upload (" + reason + ")";
}

DisplayChoice choose_display_path(bool interop_built, const std::string& backend, bool backend_can,
                                  const std::string& interop_failure) {
  DisplayChoice c;
  if (!backend_can)
    c.reason = "the " + backend + " backend renders into host memory";
  else if (!interop_built)
    c.reason = "this octrace was built without CUDA-OpenGL interop";
  else if (!interop_failure.empty())
    c.reason = "CUDA-OpenGL interop unavailable: " + interop_failure;
  else
    c.path = DisplayPath::cuda_gl_interop;
  return c;
}

void RedrawSignal::request() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    pending_ = true;
  }
  cv_.notify_all();
}

void RedrawSignal::stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopped_ = true;
  }
  cv_.notify_all();
}

bool RedrawSignal::take() {
  if (stopped_ || !(pending_ || continuous_)) return false;
  pending_ = false;
  return true;
}

bool RedrawSignal::wait() {
  std::unique_lock<std::mutex> lock(mutex_);
  cv_.wait(lock, [this] { return due(); });
  return take();
}

bool RedrawSignal::wait_for(std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(mutex_);
  cv_.wait_for(lock, timeout, [this] { return due(); });
  return take();
}

std::string ViewSession::kernel_variant() const { return renderer_->data().device_scene->variant; }
std::uint64_t ViewSession::octree_bytes() const {
  return renderer_->data().run.prepared.layout_stats.bytes;
}
std::uint64_t ViewSession::octree_nodes() const {
  return renderer_->data().run.prepared.layout_stats.nodes;
}
double ViewSession::build_ms() const { return renderer_->data().run.build_ms; }

}  // namespace octrace::view
