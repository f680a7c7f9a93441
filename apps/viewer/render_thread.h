// The viewer's render thread (view_window.cpp): it owns the ViewSession while the window runs,
// renders when the window asks for a changed frame (RedrawSignal; continuously with --frames), and
// hands each finished frame back. On the interop path it asks the window's thread, which owns the
// OpenGL context, to map the pixel buffer into CUDA, renders into the mapped pointer, and hands it
// back to be unmapped; if mapping or rendering into it fails it stays on the host upload.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "view_session.h"

namespace octrace::view {

// What the window asks the render thread for; gen counts the changes.
struct Request {
  Camera camera;
  std::vector<api::Light> lights;
  cli::SceneOptions so;
  cli::ViewOptions vo;
  std::uint32_t width = 0, height = 0;
  std::uint64_t gen = 0;
};

// What the render thread last finished.
struct Result {
  std::vector<OctPixel> pixels;
  std::vector<std::uint8_t> rgba;
  std::uint32_t width = 0, height = 0;
  FrameReport report;
  std::string backend, device, variant, error;
  std::uint64_t octree_bytes = 0, octree_nodes = 0, frames = 0;
  double build_ms = 0.0;
  cli::SceneOptions so;  // the settings in force (the last good ones after an error)
  cli::ViewOptions vo;
  bool in_pbo = false;    // the frame was written into the mapped pixel buffer (interop path)
  bool used_pbo = false;  // the pixel buffer was mapped for this frame (unmap it, even on error)
  DisplayChoice display;  // the path of this frame
};

class RenderThread {
 public:
  RenderThread(ViewSession& s, Request first, bool continuous);
  ~RenderThread();
  void submit(const Request& r);
  // Copies the newest finished frame into out when it is newer than out.frames.
  bool fetch(Result& out);
  // The interop handshake, on the window's thread: the bytes of mapped pixel buffer the render
  // thread waits for (0: none), then give_target with the mapped pointer, or refuse_target with
  // why it could not be mapped (the render thread then stays on the host upload).
  std::size_t wanted_target();
  void give_target(void* ptr, std::size_t bytes);
  void refuse_target(const std::string& why);

 private:
  // Waits for the window's thread to map the pixel buffer; nullptr when it could not, or on stop.
  void* await_target(std::size_t bytes, std::size_t& got);
  void render_frame(const Request& q, Result& r);
  void loop();

  ViewSession& session_;
  std::mutex mutex_;
  std::condition_variable target_cv_;
  Request request_;
  Result result_;
  bool stop_ = false;
  std::size_t want_bytes_ = 0, target_bytes_ = 0;
  void* target_ = nullptr;
  std::string interop_failure_;  // sticky: once interop failed the viewer stays on the upload
  RedrawSignal signal_;
  std::thread thread_;
};

}  // namespace octrace::view
