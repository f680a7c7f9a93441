// The viewer's window (GLFW, OpenGL, Dear ImGui): built only when those were found at configure
// time (OCTRACE_HAVE_VIEWER_WINDOW); apps/viewer/cmd_view.cpp says so otherwise.
#pragma once

#include <cstdint>
#include <vector>

#include "view_session.h"

namespace octrace::view {

struct WindowOptions {
  unsigned width = 512, height = 512;  // the window's first size; frames follow its framebuffer
  int frames = 0;  // exit once this many frames were displayed (0: run until the window is closed)
  double seconds = 0;  // with frames 0: close after this many seconds (0: when the window closes)
  bool capture_window = false;  // read the whole window (frame and panel) back before closing
};

// The frame on the screen when the loop ended: as rendered (before the sRGB conversion) on the
// host upload path; on the interop path, where the frame never was in host memory, as the texture
// read back (frame_rgb, sRGB bytes, rows top first) once the loop ended.
struct ShownFrame {
  std::vector<OctPixel> pixels;
  std::vector<std::uint8_t> frame_rgb;  // interop path only
  DisplayChoice display;                // the path of that frame
  std::uint32_t width = 0, height = 0;
  int displayed = 0;                     // frames shown in all
  std::vector<std::uint8_t> window_rgb;  // with capture_window: the window, sRGB, rows top first
  std::uint32_t window_width = 0, window_height = 0;
};

// Opens the window and runs the display loop until it is closed or `frames` frames were shown.
// Throws Error "view: no display ..." when no window can be opened.
ShownFrame run_view_window(ViewSession& session, const WindowOptions& options);

}  // namespace octrace::view
