// The viewer's rendering state without a window: the loaded scene, the settings the panel edits
// (backend, layout, traversal, effects, accuracy knobs, path limits), the camera and lights the
// user moves, and the scene resident on the chosen backend. It runs on the library API
// (octrace/octrace.h) as `octrace render` does, with the CLI's option names and checks
// (apps/cli_common.h), so a viewer frame and a render of the same options are the same pixels
// (tests/test_viewer_logic.cpp, tests/test_cli_view.cpp).
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "cli_common.h"
#include "octrace/backend.h"
#include "octrace/octrace.h"
#include "octrace/scene.h"

namespace octrace::view {

// What one rendered frame reports to the panel.
struct FrameReport {
  double frame_ms = 0.0;  // the backend's render call
  RayCounts rays;
  double mrays = 0.0;
};

class ViewSession {
 public:
  // Loads so.scene and prepares it on so.backend; throws the CLI's errors (OptionError naming the
  // option, InputError naming the file and line, BackendUnavailable).
  ViewSession(const cli::SceneOptions& so, const cli::ViewOptions& vo);

  // Applies new settings. The renderer (backend, tree, upload) is rebuilt only when a setting it
  // depends on changed; the frame settings (--spp, --offset, --max-bounces) are checked and kept.
  // On an error nothing changes and the error propagates, so the caller can report it and keep
  // the last good settings.
  void configure(const cli::SceneOptions& so, const cli::ViewOptions& vo);

  // Renders the current camera and lights at width x height into pixels (row order, top first).
  FrameReport render(std::uint32_t width, std::uint32_t height, std::vector<OctPixel>& pixels);

  // The interop path (docs/viewer.md): true when the backend renders display pixels straight into
  // its device memory (the CUDA backend), and one frame so, RGBA8 rows top first at device_rgba,
  // `bytes` >= 4 * width * height long (an OpenGL pixel buffer mapped into CUDA).
  bool renders_display_to_device() const;
  FrameReport render_display(std::uint32_t width, std::uint32_t height, void* device_rgba,
                             std::size_t bytes);

  const api::Scene& scene() const { return scene_; }
  const cli::SceneOptions& scene_options() const { return so_; }
  const cli::ViewOptions& view_options() const { return vo_; }
  std::string backend_name() const { return renderer_->backend(); }
  std::string device_description() const { return renderer_->device(); }
  std::string kernel_variant() const;
  std::uint64_t octree_bytes() const;
  std::uint64_t octree_nodes() const;
  double build_ms() const;

  Camera camera;                   // starts as `octrace render` frames the scene
  std::vector<api::Light> lights;  // starts as the scene's

 private:
  // The API view of the current camera, lights and frame settings at width x height.
  api::View view(std::uint32_t width, std::uint32_t height, const cli::ViewOptions& vo) const;

  api::Scene scene_;
  cli::SceneOptions so_;
  cli::ViewOptions vo_;
  std::unique_ptr<api::Renderer> renderer_;
};

// How a frame reaches the window's pixel buffer object: mapped into CUDA and written by the CUDA
// backend on the device (the thesis's system, section 4.1), or rendered to host memory and
// uploaded.
enum class DisplayPath { host_upload, cuda_gl_interop };
struct DisplayChoice {
  DisplayPath path = DisplayPath::host_upload;
  std::string reason;            // why not interop, for host_upload
  std::string describe() const;  // "cuda-gl interop ..." or "host upload (<reason>)"
};
// interop_built: the viewer was built with CUDA-OpenGL interop; backend_can: the session's backend
// renders into device memory; interop_failure: empty, or why registering or mapping the buffer,
// or rendering into it, failed (after which the viewer stays on the host upload).
DisplayChoice choose_display_path(bool interop_built, const std::string& backend, bool backend_can,
                                  const std::string& interop_failure);

// When the render thread renders: once per change of the camera, lights, settings or window
// size, and continuously only with --frames (the headless runs count frames). An unchanged view
// is not rendered again, so an idle viewer leaves the device idle.
class RedrawSignal {
 public:
  explicit RedrawSignal(bool continuous) : continuous_(continuous) {}
  void request();  // something changed: render once more
  void stop();     // wait() returns false from now on
  // Blocks until a frame is due (a request since the last return, or always when continuous) and
  // returns true; false once stopped. wait_for also returns false when `timeout` passed first.
  bool wait();
  bool wait_for(std::chrono::milliseconds timeout);

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  bool due() const { return stopped_ || pending_ || continuous_; }
  bool take();           // with mutex_ held, after waiting
  bool pending_ = true;  // the first frame
  bool continuous_;
  bool stopped_ = false;
};

// True when a and b make the same renderer (every setting api::Renderer reads).
bool same_renderer(const cli::SceneOptions& a, const cli::SceneOptions& b);

}  // namespace octrace::view
