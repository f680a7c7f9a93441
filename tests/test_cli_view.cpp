// `octrace view` from the command line: without a display it says so and exits non-zero; under
// xvfb-run (Debian's xvfb) it renders N frames through the window's pixel buffer object and writes
// the last one shown, which must be byte for byte the PNG `octrace render` writes of the same
// options, on every usable backend and for a moved camera. Skipped, with the reason, when the
// viewer was built without its window or xvfb-run is missing.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "test_support.h"

namespace octrace {
namespace {

using Result = test::CommandResult;

bool viewer_built() {
  const Result r = test::run_octrace("view builtin:sphere:1 --width 8 --height 8 --frames 1",
                                     "env -u DISPLAY -u WAYLAND_DISPLAY");
  return r.out.find("built without the viewer") == std::string::npos;
}

bool have_xvfb() { return std::system("command -v xvfb-run > /dev/null 2>&1") == 0; }

TEST(CliView, WithoutADisplayItSaysSoAndFails) {
  const auto png = test::scratch_dir() / "never.png";
  const Result r = test::run_octrace("view builtin:room --frames 1 --screenshot " + png.string(),
                                     "env -u DISPLAY -u WAYLAND_DISPLAY");
  EXPECT_NE(r.code, 0) << r.out;
  if (viewer_built())
    EXPECT_NE(r.out.find("no display"), std::string::npos) << r.out;
  else
    EXPECT_NE(r.out.find("built without the viewer"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(png));
}

TEST(CliView, BadOptionsAreRefusedBeforeAWindowOpens) {
  Result r = test::run_octrace("view builtin:room --frames 0");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.out.find("--frames"), std::string::npos) << r.out;
  if (!viewer_built()) GTEST_SKIP() << "octrace was built without the viewer window";
  r = test::run_octrace("view builtin:room --frames 1 --layout sparse --traversal bfs",
                        "env -u DISPLAY -u WAYLAND_DISPLAY");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.out.find("--traversal"), std::string::npos) << r.out;
  r = test::run_octrace("view builtin:room --frames 1 --screenshot /no/such/dir/x.png",
                        "env -u DISPLAY -u WAYLAND_DISPLAY");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.out.find("--screenshot"), std::string::npos) << r.out;
}

class CliViewXvfb : public ::testing::TestWithParam<const char*> {};

TEST_P(CliViewXvfb, ScreenshotIsTheRenderOfTheSameOptions) {
  if (!viewer_built()) GTEST_SKIP() << "octrace was built without the viewer window";
  if (!have_xvfb()) GTEST_SKIP() << "xvfb-run is not installed (Debian: xvfb)";
  const std::string opts = GetParam();
  const Result info = test::run_octrace("info");
  if (opts.find("--backend opencl") != std::string::npos &&
      info.out.find("opencl  usable") == std::string::npos)
    GTEST_SKIP() << "no usable OpenCL device";
  const auto dir = test::scratch_dir();
  const auto shot = dir / "shot.png", ref = dir / "ref.png";
  const std::string common = opts + " --width 72 --height 48";
  const Result v = test::run_octrace("view " + common + " --frames 2 --screenshot " + shot.string(),
                                     "xvfb-run -a");
  ASSERT_EQ(v.code, 0) << v.out;
  EXPECT_NE(v.out.find(" frames displayed"), std::string::npos) << v.out;
  const Result r = test::run_octrace("render " + common + " -o " + ref.string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(test::slurp(shot) == test::slurp(ref)) << "the viewer's frame differs from render's";
}

std::uint32_t be32(const std::string& s, std::size_t at) {
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < 4; ++i) v = (v << 8) | static_cast<unsigned char>(s.at(at + i));
  return v;
}

TEST(CliView, WindowShotIsTheWholeWindowWithThePanel) {
  if (!viewer_built()) GTEST_SKIP() << "octrace was built without the viewer window";
  if (!have_xvfb()) GTEST_SKIP() << "xvfb-run is not installed (Debian: xvfb)";
  const auto dir = test::scratch_dir();
  const auto win = dir / "win.png", frame = dir / "frame.png";
  const Result v = test::run_octrace(
      "view builtin:room --width 160 --height 120 --frames 1 "
      "--window-shot " +
          win.string() + " --screenshot " + frame.string(),
      "xvfb-run -a");
  ASSERT_EQ(v.code, 0) << v.out;
  const std::string w = test::slurp(win), f = test::slurp(frame);
  ASSERT_GT(w.size(), 24u);
  EXPECT_EQ(be32(w, 16), 160u);  // IHDR width and height
  EXPECT_EQ(be32(w, 20), 120u);
  EXPECT_TRUE(w != f) << "the window capture has no panel over the frame";
  const Result no_frames = test::run_octrace("view builtin:room --window-shot " + win.string());
  EXPECT_NE(no_frames.code, 0);
  EXPECT_NE(no_frames.out.find("--frames"), std::string::npos) << no_frames.out;
}

// The CUDA-OpenGL interop path (docs/viewer.md): with --backend cuda the viewer maps its pixel
// buffer into CUDA and the backend writes the display pixels there, so the screenshot is the
// texture read back; it must be the PNG `octrace render --backend cuda` writes, and the log must
// name the interop path. Skipped without a CUDA device. xvfb-run's OpenGL is Mesa's, not on the
// GPU, so there the viewer falls back to the host upload (checked to match render) and the test
// skips saying so; OCTRACE_VIEW_GPU_DISPLAY names an X display on the NVIDIA GPU to run it on
// instead, and then a fallback fails the test.
TEST(CliView, CudaInteropScreenshotIsTheRenderOfTheSameOptions) {
  if (!viewer_built()) GTEST_SKIP() << "octrace was built without the viewer window";
  const Result info = test::run_octrace("info");
  const std::size_t at = info.out.find("  cuda ");
  const std::string cuda_line =
      at == std::string::npos ? "" : info.out.substr(at + 2, info.out.find('\n', at) - at - 2);
  if (cuda_line.find("usable") == std::string::npos || cuda_line.find("not usable") == 0)
    GTEST_SKIP() << "no usable CUDA device: " << (cuda_line.empty() ? info.out : cuda_line);
  const char* gpu_display = std::getenv("OCTRACE_VIEW_GPU_DISPLAY");
  if (!gpu_display && !have_xvfb()) GTEST_SKIP() << "xvfb-run is not installed (Debian: xvfb)";
  const std::string wrap =
      gpu_display ? std::string("env DISPLAY=") + gpu_display : std::string("xvfb-run -a");
  const auto dir = test::scratch_dir();
  const auto shot = dir / "cuda_shot.png", ref = dir / "cuda_ref.png";
  const std::string common = "builtin:room --backend cuda --spp 2 --width 72 --height 48";
  const Result v =
      test::run_octrace("view " + common + " --frames 3 --screenshot " + shot.string(), wrap);
  ASSERT_EQ(v.code, 0) << v.out;
  const Result r = test::run_octrace("render " + common + " -o " + ref.string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(test::slurp(shot) == test::slurp(ref)) << "the viewer's frame differs from render's";
  if (v.out.find("display path: cuda-gl interop") != std::string::npos) {
    EXPECT_NE(v.out.find("display path cuda-gl interop\n"), std::string::npos)
        << "the last frame was not on the interop path: " << v.out;
    EXPECT_EQ(v.out.find("display path: host upload"), std::string::npos) << v.out;
    return;
  }
  if (!gpu_display && v.out.find("is not on a CUDA device") != std::string::npos)
    GTEST_SKIP() << "xvfb-run's OpenGL is not on the GPU, so the viewer used (and matched on) the "
                    "host upload; set OCTRACE_VIEW_GPU_DISPLAY to an X display on the NVIDIA GPU "
                    "to test the interop path. The viewer said: "
                 << v.out;
  ADD_FAILURE() << "the CUDA backend did not use the interop path: " << v.out;
}

// An unchanged view is rendered once, not once per window frame: for 1.5 seconds nothing moves,
// so the render thread renders the first frame (a second only if the window manager resized the
// window at the start) and then waits; rendering every frame would show hundreds of 16x16 frames.
TEST(CliView, AnUnchangedViewIsRenderedOnce) {
  if (!viewer_built()) GTEST_SKIP() << "octrace was built without the viewer window";
  if (!have_xvfb()) GTEST_SKIP() << "xvfb-run is not installed (Debian: xvfb)";
  const Result v = test::run_octrace(
      "view builtin:sphere:1 --backend tbb --width 16 --height 16 --seconds 1.5", "xvfb-run -a");
  ASSERT_EQ(v.code, 0) << v.out;
  const std::size_t line = v.out.find(" frames displayed");
  ASSERT_NE(line, std::string::npos) << v.out;
  const std::size_t start = v.out.rfind("view: ", line);
  ASSERT_NE(start, std::string::npos) << v.out;
  const int frames = std::stoi(v.out.substr(start + 6, line - start - 6));
  EXPECT_GE(frames, 1) << v.out;
  EXPECT_LE(frames, 2) << v.out;
  const Result bad = test::run_octrace("view builtin:sphere:1 --seconds 0");
  EXPECT_NE(bad.code, 0);
  EXPECT_NE(bad.out.find("--seconds"), std::string::npos) << bad.out;
}

// Without the CUDA backend, or with another backend, the viewer says it uploads the host image.
TEST(CliView, HostBackendSaysItUploads) {
  if (!viewer_built()) GTEST_SKIP() << "octrace was built without the viewer window";
  if (!have_xvfb()) GTEST_SKIP() << "xvfb-run is not installed (Debian: xvfb)";
  const Result v = test::run_octrace(
      "view builtin:sphere:1 --backend tbb --width 16 --height 16 --frames 1", "xvfb-run -a");
  ASSERT_EQ(v.code, 0) << v.out;
  EXPECT_NE(v.out.find("display path: host upload (the tbb backend renders into host memory)"),
            std::string::npos)
      << v.out;
  EXPECT_NE(v.out.find("on tbb, display path host upload\n"), std::string::npos) << v.out;
}

INSTANTIATE_TEST_SUITE_P(
    Settings, CliViewXvfb,
    ::testing::Values(
        "builtin:default --backend tbb",
        "builtin:default --backend opencl --layout hash --traversal bfs",
        "builtin:room --backend tbb --eye 0.5,1.2,3 --target 0,0.8,0 --fov 50 --spp 4",
        "builtin:sphere:2 --backend tbb --layout linear --triangle mt"));

}  // namespace
}  // namespace octrace
