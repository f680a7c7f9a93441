// The viewer without a window: its camera motions, the camera written back as render options, and
// the session that renders the panel's settings (apps/viewer). A session frame must be the frame
// `octrace render` makes of the same options, and a bad setting must leave the session as it was.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <glm/glm.hpp>
#include <sstream>
#include <thread>

#include "api_detail.h"
#include "cli_common.h"
#include "octrace/error.h"
#include "octrace/octrace.h"
#include "orbit_camera.h"
#include "view_session.h"

namespace octrace {
namespace {

Camera test_camera() {
  Camera c;
  c.eye = {1.5f, 0.75f, 4.0f};
  c.target = {0.25f, -0.5f, 0.125f};
  c.up = {0.0f, 1.0f, 0.0f};
  c.fov_deg = 40.0f;
  return c;
}

float dist(const Camera& c) { return glm::length(c.eye - c.target); }

TEST(ViewerCamera, OrbitKeepsTargetDistanceAndUp) {
  const Camera c = test_camera();
  const Camera o = view::orbit(c, 0.7f, -0.3f);
  EXPECT_EQ(o.target, c.target);
  EXPECT_EQ(o.up, c.up);
  EXPECT_NEAR(dist(o), dist(c), 1e-5f * dist(c));
  EXPECT_GT(glm::length(o.eye - c.eye), 0.1f);
  // A full turn of yaw comes back; yaw and its inverse cancel.
  const Camera back = view::orbit(view::orbit(c, 0.4f, 0.0f), -0.4f, 0.0f);
  EXPECT_NEAR(glm::length(back.eye - c.eye), 0.0f, 1e-5f * dist(c));
  // Yaw about the up axis keeps the eye's height above the target.
  EXPECT_NEAR(view::orbit(c, 1.3f, 0.0f).eye.y, c.eye.y, 1e-5f);
}

TEST(ViewerCamera, OrbitNeverFlipsOverThePole) {
  Camera c = test_camera();
  for (int i = 0; i < 100; ++i) c = view::orbit(c, 0.0f, 0.1f);  // 10 radians of pitch asked
  const glm::vec3 dir = glm::normalize(c.eye - c.target);
  EXPECT_LT(std::abs(glm::dot(dir, c.up)), 0.99986f);
  EXPECT_NO_THROW(make_frame(c, {}, glm::vec3(0.0f), 8, 8));  // still a valid camera
}

TEST(ViewerCamera, PanMovesEyeAndTargetTogetherInTheViewPlane) {
  const Camera c = test_camera();
  const Camera p = view::pan(c, 0.25f, -0.1f);
  const glm::vec3 shift = p.eye - c.eye;
  EXPECT_NEAR(glm::length(shift - (p.target - c.target)), 0.0f, 1e-5f);
  const glm::vec3 forward = glm::normalize(c.target - c.eye);
  EXPECT_NEAR(glm::dot(shift, forward), 0.0f, 1e-5f);
  // A pan of dx = 1 moves by the image height at the target's distance.
  const float height = 2.0f * dist(c) * std::tan(0.5f * glm::radians(c.fov_deg));
  EXPECT_NEAR(glm::length(view::pan(c, 1.0f, 0.0f).eye - c.eye), height, 1e-4f * height);
}

TEST(ViewerCamera, ZoomScalesTheDistanceAndStopsShortOfTheTarget) {
  const Camera c = test_camera();
  EXPECT_NEAR(dist(view::zoom(c, 1.0f)), 0.9f * dist(c), 1e-5f * dist(c));
  EXPECT_NEAR(dist(view::zoom(c, -2.0f)), dist(c) / 0.81f, 1e-5f * dist(c));
  Camera z = c;
  for (int i = 0; i < 1000; ++i) z = view::zoom(z, 5.0f);
  EXPECT_GT(dist(z), 0.0f);
  EXPECT_NO_THROW(make_frame(z, {}, glm::vec3(0.0f), 8, 8));
}

TEST(ViewerCamera, PrintedOptionsGiveBackTheSameFrame) {
  // Values that need all nine digits: the printed options must parse back to the same floats.
  Camera c = view::orbit(test_camera(), 0.123456f, 0.0654321f);
  c.fov_deg = 37.1234567f;
  const std::string text = view::camera_cli_options(c);
  cli::ViewOptions v;
  std::istringstream in(text);
  std::string opt;
  while (in >> opt) {
    std::string value;
    in >> value;
    if (opt == "--eye") v.eye = value;
    if (opt == "--target") v.target = value;
    if (opt == "--up") v.up = value;
    if (opt == "--fov") v.fov = std::stof(value);
  }
  const api::View back_view = cli::to_view(v);
  Camera back;
  back.eye = {(*back_view.eye)[0], (*back_view.eye)[1], (*back_view.eye)[2]};
  back.target = {(*back_view.target)[0], (*back_view.target)[1], (*back_view.target)[2]};
  back.up = {(*back_view.up)[0], (*back_view.up)[1], (*back_view.up)[2]};
  back.fov_deg = *back_view.fov;
  EXPECT_EQ(back.eye, c.eye) << text;
  EXPECT_EQ(back.target, c.target) << text;
  EXPECT_EQ(back.up, c.up) << text;
  EXPECT_EQ(back.fov_deg, c.fov_deg) << text;
}

cli::SceneOptions small_scene() {
  cli::SceneOptions so;
  so.scene = "builtin:default";
  so.backend = "tbb";
  return so;
}

TEST(ViewerSession, FrameIsTheFrameRenderMakes) {
  const cli::SceneOptions so = small_scene();
  cli::ViewOptions vo;
  vo.width = 40;
  vo.height = 30;
  view::ViewSession session(so, vo);
  std::vector<OctPixel> got;
  const view::FrameReport rep = session.render(40, 30, got);
  EXPECT_EQ(rep.rays.primary, 40u * 30u);
  // What `octrace render` does with the same options (apps/cmd_render.cpp).
  api::Renderer renderer(cli::load_scene_with_progress(so), cli::to_settings(so));
  const std::vector<OctPixel> want =
      api::detail::render_pixels(renderer.data(), cli::to_view(vo), 1, false, {});
  ASSERT_EQ(got.size(), want.size());
  std::size_t differ = 0;
  for (std::size_t i = 0; i < got.size(); ++i)
    differ += std::memcmp(&got[i], &want[i], sizeof(OctPixel)) != 0;
  EXPECT_EQ(differ, 0u);
  // A moved camera renders a different image.
  session.camera = view::orbit(session.camera, 0.5f, 0.0f);
  std::vector<OctPixel> moved;
  session.render(40, 30, moved);
  std::size_t changed = 0;
  for (std::size_t i = 0; i < got.size(); ++i)
    changed += std::memcmp(&got[i].color, &moved[i].color, sizeof(float4)) != 0;
  EXPECT_GT(changed, got.size() / 10);
}

TEST(ViewerSession, SettingsRebuildOnlyWhatTheyChangeAndBadOnesChangeNothing) {
  cli::SceneOptions so = small_scene();
  cli::ViewOptions vo;
  view::ViewSession session(so, vo);
  const std::uint64_t sparse_bytes = session.octree_bytes();
  so.layout = "hash";
  session.configure(so, vo);
  EXPECT_EQ(session.scene_options().layout, "hash");
  EXPECT_NE(session.octree_bytes(), sparse_bytes);
  EXPECT_NE(session.kernel_variant().find("hash"), std::string::npos) << session.kernel_variant();
  vo.spp = 4;
  session.configure(so, vo);
  std::vector<OctPixel> px;
  EXPECT_EQ(session.render(8, 8, px).rays.primary, 4u * 64u);
  // Impossible settings: the CLI's errors, naming the option, and the session keeps its state.
  const auto unchanged = [&](const char* what) {
    EXPECT_EQ(session.scene_options().layout, "hash") << what;
    EXPECT_EQ(session.scene_options().traversal, "ordered") << what;
    EXPECT_EQ(session.scene_options().triangle, "watertight") << what;
    EXPECT_EQ(session.scene_options().backend, "tbb") << what;
    EXPECT_EQ(session.backend_name(), "tbb") << what;
    EXPECT_EQ(session.view_options().spp, 4u) << what;
    EXPECT_EQ(session.render(8, 8, px).rays.primary, 4u * 64u) << what;
  };
  cli::SceneOptions bad = so;
  bad.layout = "sparse";
  bad.traversal = "bfs";
  EXPECT_THROW(session.configure(bad, vo), Error);
  unchanged("sparse:bfs");
  bad = so;
  bad.triangle = "fast";
  try {
    session.configure(bad, vo);
    ADD_FAILURE() << "a bad --triangle was accepted";
  } catch (const OptionError& e) {
    EXPECT_NE(std::string(e.what()).find("--triangle"), std::string::npos) << e.what();
  }
  unchanged("--triangle fast");
  cli::ViewOptions bad_view = vo;
  bad_view.spp = 0;
  EXPECT_THROW(session.configure(so, bad_view), OptionError);
  unchanged("--spp 0");
  bad = so;
  bad.backend = "no-such-backend";
  EXPECT_THROW(session.configure(bad, vo), Error);
  unchanged("--backend no-such-backend");
}

// The display path: interop only when the backend renders into device memory, the viewer was
// built with interop and nothing failed; otherwise the host upload, with the reason.
TEST(ViewerDisplayPath, InteropOnlyWhenEverythingAllowsItAndTheReasonOtherwise) {
  using view::DisplayPath;
  EXPECT_EQ(view::choose_display_path(true, "cuda", true, "").path, DisplayPath::cuda_gl_interop);
  EXPECT_NE(view::choose_display_path(true, "cuda", true, "").describe().find("cuda-gl interop"),
            std::string::npos);
  const view::DisplayChoice tbb = view::choose_display_path(true, "tbb", false, "");
  EXPECT_EQ(tbb.path, DisplayPath::host_upload);
  EXPECT_EQ(tbb.describe(), "host upload (the tbb backend renders into host memory)");
  const view::DisplayChoice unbuilt = view::choose_display_path(false, "cuda", true, "");
  EXPECT_EQ(unbuilt.path, DisplayPath::host_upload);
  EXPECT_NE(unbuilt.reason.find("built without CUDA-OpenGL interop"), std::string::npos);
  const view::DisplayChoice failed =
      view::choose_display_path(true, "cuda", true, "the OpenGL context (llvmpipe) is not on ...");
  EXPECT_EQ(failed.path, DisplayPath::host_upload);
  EXPECT_NE(failed.describe().find("llvmpipe"), std::string::npos);
}

// A host backend has no device memory to render into: the session says so, and the backend's
// render_display refuses with a clear error rather than writing anywhere.
TEST(ViewerDisplayPath, HostBackendHasNoDeviceDisplay) {
  cli::SceneOptions so = small_scene();
  so.backend = "tbb";
  cli::ViewOptions vo;
  vo.width = 8;
  vo.height = 8;
  view::ViewSession session(so, vo);
  EXPECT_FALSE(session.renders_display_to_device());
  std::vector<std::uint8_t> rgba(8 * 8 * 4);
  try {
    session.render_display(8, 8, rgba.data(), rgba.size());
    ADD_FAILURE() << "tbb rendered into 'device' memory";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot render into device memory"), std::string::npos)
        << e.what();
  }
}

// Idle: after the first frame nothing is due until something changes; --frames renders
// continuously; stop ends the wait, also one blocked in another thread.
TEST(ViewerRedraw, RendersOnlyWhenSomethingChanged) {
  using std::chrono::milliseconds;
  view::RedrawSignal idle(false);
  EXPECT_TRUE(idle.wait_for(milliseconds(0)));  // the first frame
  EXPECT_FALSE(idle.wait_for(milliseconds(30)));
  idle.request();
  idle.request();  // two changes before the render thread looks: one frame of the newest
  EXPECT_TRUE(idle.wait_for(milliseconds(0)));
  EXPECT_FALSE(idle.wait_for(milliseconds(30)));
  std::thread later([&] {
    std::this_thread::sleep_for(milliseconds(20));
    idle.request();
  });
  EXPECT_TRUE(idle.wait());  // woken by the other thread
  later.join();
  view::RedrawSignal frames(true);
  for (int i = 0; i < 5; ++i) EXPECT_TRUE(frames.wait_for(milliseconds(0))) << i;
  std::thread stopper([&] {
    std::this_thread::sleep_for(milliseconds(20));
    idle.stop();
  });
  EXPECT_FALSE(idle.wait());
  stopper.join();
  idle.request();
  EXPECT_FALSE(idle.wait_for(milliseconds(0)));  // stopped stays stopped
}

}  // namespace
}  // namespace octrace
