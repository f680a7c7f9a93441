// `octrace view`: the interactive viewer's command. Its options are render's (scene, backend,
// layout, traversal, knobs, camera, size), plus --frames and --screenshot for runs without a
// person at the window (the CI test under xvfb-run). Without the window parts at build time, or
// without a display, it says so and exits non-zero.
#include <fmt/format.h>

#include <memory>
#include <optional>

#include "cli_commands.h"
#include "cli_common.h"
#include "octrace/error.h"
#include "octrace/image_io.h"
#include "output_files.h"
#include "view_session.h"
#if OCTRACE_HAVE_VIEWER_WINDOW
#include "view_window.h"
#endif

namespace octrace::cli {

namespace {

struct ViewArgs {
  SceneOptions scene;
  ViewOptions view;
  std::optional<int> frames;
  std::optional<double> seconds;
  std::string screenshot;
  std::string window_shot;
};

int run_view(const ViewArgs& a) {
  if (a.frames && *a.frames < 1)
    throw OptionError("--frames", fmt::format("{} is not a positive count", *a.frames));
  if (a.seconds && !(*a.seconds > 0 && *a.seconds <= 86400))
    throw OptionError("--seconds", fmt::format("{} is not a duration in (0, 86400]", *a.seconds));
  if (a.seconds && a.frames) throw OptionError("--seconds", "cannot be combined with --frames");
#if !OCTRACE_HAVE_VIEWER_WINDOW
  throw Error(
      "view: this octrace was built without the viewer (GLFW 3.3, OpenGL or Dear ImGui was not "
      "found, or was disabled, at configure time; cmake/install_deps.sh installs libglfw3-dev and "
      "libimgui-dev)");
#else
  apply_memory_budget(a.scene);
  OutputFiles outputs;
  if (!a.screenshot.empty()) outputs.add("--screenshot", a.screenshot);
  if (!a.window_shot.empty()) outputs.add("--window-shot", a.window_shot);
  if ((!a.screenshot.empty() || !a.window_shot.empty()) && !a.frames)
    throw OptionError(a.screenshot.empty() ? "--window-shot" : "--screenshot",
                      "needs --frames N (the image is taken when the N-th frame is shown)");
  outputs.check_not_inputs(scene_input_paths(a.scene));
  require_image_memory(a.view, sizeof(OctPixel) * 2 + 8);  // the frame, its copy, RGBA bytes
  view::ViewSession session(a.scene, a.view);
  view::WindowOptions w;
  w.width = a.view.width;
  w.height = a.view.height;
  w.frames = a.frames.value_or(0);
  w.seconds = a.seconds.value_or(0.0);
  w.capture_window = !a.window_shot.empty();
  const view::ShownFrame shown = view::run_view_window(session, w);
  if (!a.screenshot.empty()) {
    if (!shown.frame_rgb.empty())  // the interop path: the frame as the texture holds it
      outputs.stage("--screenshot",
                    encode_png_rgb8(a.screenshot, shown.frame_rgb, shown.width, shown.height));
    else if (shown.pixels.empty())
      throw Error(fmt::format("{}: no frame was displayed to write", a.screenshot));
    else
      outputs.stage("--screenshot",
                    encode_png(a.screenshot, shown.pixels, shown.width, shown.height));
  }
  if (!a.window_shot.empty())
    outputs.stage("--window-shot", encode_png_rgb8(a.window_shot, shown.window_rgb,
                                                   shown.window_width, shown.window_height));
  outputs.commit();
  return 0;
#endif
}

}  // namespace

std::function<int()> register_view(CLI::App& app) {
  auto args = std::make_shared<ViewArgs>();
  CLI::App* sub = app.add_subcommand(
      "view", "open a window that renders the scene continuously (docs/viewer.md)");
  add_scene_options(*sub, args->scene, true);
  add_view_options(*sub, args->view);
  sub->add_option("--frames", args->frames,
                  "close once N frames were displayed (and the panel drawn)");
  sub->add_option("--seconds", args->seconds,
                  "close after S seconds, rendering only frames that changed (as when a person "
                  "watches; the log says how many were rendered)");
  sub->add_option("--screenshot", args->screenshot,
                  "with --frames: write the last displayed frame as PNG (as render writes it)");
  sub->add_option("--window-shot", args->window_shot,
                  "with --frames: write the whole window, panel included, as PNG");
  return [sub, args]() { return sub->parsed() ? run_view(*args) : -1; };
}

}  // namespace octrace::cli
