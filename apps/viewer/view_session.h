// The viewer's rendering state without a window: the loaded scene, the settings the panel edits
// (backend, layout, traversal, effects, accuracy knobs, path limits), the camera and lights the
// user moves, and the scene resident on the chosen backend. Settings go through the same parsing
// and pipeline as `octrace render` (apps/cli_common.h), so a viewer frame and a render of the same
// options are the same pixels (tests/test_viewer_logic.cpp).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "cli_common.h"
#include "octrace/backend.h"
#include "octrace/scene.h"

namespace octrace::view {

// What one rendered frame reports to the panel.
struct FrameReport {
  double frame_ms = 0.0;  // the backend's render call, wall clock
  RayCounts rays;
  double mrays = 0.0;
};

class ViewSession {
 public:
  // Loads so.scene and prepares it on so.backend; throws the CLI's errors (OptionError naming the
  // option, InputError naming the file and line, BackendUnavailable).
  ViewSession(const cli::SceneOptions& so, const cli::ViewOptions& vo);
  ~ViewSession();

  // Applies new settings. The tree is rebuilt only when a setting it depends on changed, the
  // backend re-created only when its name or device changed. On an error nothing changes and the
  // error propagates, so the caller can report it and keep the last good settings.
  void configure(const cli::SceneOptions& so, const cli::ViewOptions& vo);

  // Renders the current camera and lights at width x height into pixels (row order, top first).
  FrameReport render(std::uint32_t width, std::uint32_t height, std::vector<OctPixel>& pixels);

  const Scene& scene() const { return scene_; }
  const cli::SceneOptions& scene_options() const { return so_; }
  const cli::ViewOptions& view_options() const { return vo_; }
  const std::string& backend_name() const { return backend_name_; }
  std::string device_description() const;
  std::string kernel_variant() const;
  std::uint64_t octree_bytes() const { return octree_bytes_; }
  std::uint64_t octree_nodes() const { return octree_nodes_; }
  double build_ms() const { return build_ms_; }

  Camera camera;                   // starts as `octrace render` would frame the scene
  std::vector<PointLight> lights;  // starts as the scene's

 private:
  Scene scene_;
  cli::SceneOptions so_;
  cli::ViewOptions vo_;
  std::string backend_name_;
  std::unique_ptr<Backend> backend_;
  std::unique_ptr<DeviceScene> device_;
  std::uint64_t octree_bytes_ = 0, octree_nodes_ = 0;
  double build_ms_ = 0.0;
};

// True when a and b build the same tree and kernel mask (everything prepare_run reads).
bool same_pipeline(const cli::SceneOptions& a, const cli::SceneOptions& b);

}  // namespace octrace::view
