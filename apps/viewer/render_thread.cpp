// The viewer's render thread (render_thread.h): renders on request, on the host upload path or
// into the pixel buffer the window's thread mapped into CUDA.
#include "render_thread.h"

#include <GLFW/glfw3.h>

#include "octrace/image_io.h"

namespace octrace::view {

namespace {
#if OCTRACE_HAVE_CUDA_GL_INTEROP
constexpr bool kInteropBuilt = true;
#else
constexpr bool kInteropBuilt = false;
#endif
}  // namespace

RenderThread::RenderThread(ViewSession& s, Request first, bool continuous)
    : session_(s), request_(std::move(first)), signal_(continuous) {
  thread_ = std::thread([this] { loop(); });
}

RenderThread::~RenderThread() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  target_cv_.notify_all();
  signal_.stop();
  thread_.join();
}

void RenderThread::submit(const Request& r) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const std::uint64_t gen = request_.gen + 1;
    request_ = r;
    request_.gen = gen;
  }
  signal_.request();
}

bool RenderThread::fetch(Result& out) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (result_.frames == out.frames) return false;
  out = result_;
  return true;
}

std::size_t RenderThread::wanted_target() {
  std::lock_guard<std::mutex> lock(mutex_);
  return target_ ? 0 : want_bytes_;
}

void RenderThread::give_target(void* ptr, std::size_t bytes) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    target_ = ptr;
    target_bytes_ = bytes;
  }
  target_cv_.notify_all();
}

void RenderThread::refuse_target(const std::string& why) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    interop_failure_ = why.empty() ? "the pixel buffer could not be mapped" : why;
  }
  target_cv_.notify_all();
}

void* RenderThread::await_target(std::size_t bytes, std::size_t& got) {
  std::unique_lock<std::mutex> lock(mutex_);
  want_bytes_ = bytes;
  target_ = nullptr;
  glfwPostEmptyEvent();  // wake the window's event wait
  target_cv_.wait(lock, [&] { return stop_ || target_ || !interop_failure_.empty(); });
  want_bytes_ = 0;
  void* t = stop_ ? nullptr : target_;
  got = target_bytes_;
  target_ = nullptr;
  return t;
}

void RenderThread::render_frame(const Request& q, Result& r) {
  std::string failure;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    failure = interop_failure_;
  }
  r.display = choose_display_path(kInteropBuilt, session_.backend_name(),
                                  session_.renders_display_to_device(), failure);
  r.in_pbo = r.used_pbo = false;
  if (r.display.path == DisplayPath::cuda_gl_interop) {
    std::size_t got = 0;
    void* target = await_target(static_cast<std::size_t>(q.width) * q.height * 4, got);
    if (target) {
      r.used_pbo = true;
      try {
        r.report = session_.render_display(q.width, q.height, target, got);
        r.in_pbo = true;
        r.pixels.clear();
        r.rgba.clear();
        return;
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(mutex_);
        interop_failure_ = e.what();
      }
    }
    std::lock_guard<std::mutex> lock(mutex_);
    if (stop_) return;
    r.display = choose_display_path(kInteropBuilt, session_.backend_name(), true, interop_failure_);
  }
  try {
    r.report = session_.render(q.width, q.height, r.pixels);
  } catch (const std::exception& e) {
    r.error = e.what();
  }
  r.rgba.resize(r.pixels.size() * 4);
  for (std::size_t i = 0; i < r.pixels.size(); ++i) {
    const float4& c = r.pixels[i].color;
    r.rgba[4 * i + 0] = to_srgb8(c.x);
    r.rgba[4 * i + 1] = to_srgb8(c.y);
    r.rgba[4 * i + 2] = to_srgb8(c.z);
    r.rgba[4 * i + 3] = 255;
  }
}

void RenderThread::loop() {
  Result r;
  std::uint64_t applied = ~0ull;
  while (signal_.wait()) {
    Request q;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (stop_) return;
      q = request_;
    }
    session_.camera = q.camera;
    session_.lights = q.lights;
    if (q.gen != applied) {
      applied = q.gen;
      try {
        session_.configure(q.so, q.vo);
        r.error.clear();
      } catch (const std::exception& e) {
        r.error = e.what();
      }
    }
    render_frame(q, r);
    r.width = q.width;
    r.height = q.height;
    r.backend = session_.backend_name();
    r.device = session_.device_description();
    r.variant = session_.kernel_variant();
    r.octree_bytes = session_.octree_bytes();
    r.octree_nodes = session_.octree_nodes();
    r.build_ms = session_.build_ms();
    r.so = session_.scene_options();
    r.vo = session_.view_options();
    ++r.frames;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      result_ = r;
    }
    glfwPostEmptyEvent();  // wake the window to show it
  }
}

}  // namespace octrace::view
