// The viewer's window (GLFW, OpenGL, Dear ImGui): built only when those were found at configure
// time (OCTRACE_HAVE_VIEWER_WINDOW); apps/viewer/cmd_view.cpp says so otherwise.
#pragma once

#include <cstdint>
#include <vector>

#include "view_session.h"

namespace octrace::view {

struct WindowOptions {
  unsigned width = 512, height = 512;  // the window's first size; frames follow its framebuffer
  int frames = 0;  // exit after this many displayed frames (0: run until the window is closed)
};

// The frame on the screen when the loop ended, as rendered (before the sRGB conversion).
struct ShownFrame {
  std::vector<OctPixel> pixels;
  std::uint32_t width = 0, height = 0;
  int displayed = 0;  // frames shown in all
};

// Opens the window and runs the display loop until it is closed or `frames` frames were shown.
// Throws Error "view: no display ..." when no window can be opened.
ShownFrame run_view_window(ViewSession& session, const WindowOptions& options);

}  // namespace octrace::view
