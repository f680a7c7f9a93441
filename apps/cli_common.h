// Options and steps shared by the octrace subcommands.
#pragma once

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "octrace/pipeline.h"
#include "octrace/registry.h"
#include "octrace/scene.h"

namespace octrace::cli {

struct SceneOptions {
  std::string scene = "builtin:default";
  std::string layout = "sparse";
  std::string traversal = "ordered";
  int max_depth = 7;
  int max_prims_per_leaf = 8;
  double max_layout_mb = 2048.0;
  std::optional<double> max_memory_mb;  // unset: octrace::default_memory_budget()
  std::string backend = "tbb";
  std::string device;
  std::vector<unsigned> block{8, 8};
  std::string normals = "file";   // file | computed | flat (NormalMode)
  std::string features = "auto";  // auto | all | LIST (parse_features)
  std::string triangle = "watertight", sphere = "robust", box = "robust";  // docs/accuracy.md
};

struct ViewOptions {
  std::string eye, target, up;  // "x,y,z"; empty keeps the scene's camera
  std::optional<float> fov;
  unsigned width = 512, height = 512;
  unsigned max_bounces = kDefaultMaxBounces;  // docs/shading.md
  unsigned spp = 1;                           // samples per pixel (docs/accuracy.md)
  std::string offset = "error-bound";         // secondary-ray origins (parse_offset)
};

void add_scene_options(CLI::App& app, SceneOptions& o, bool with_backend);
void add_view_options(CLI::App& app, ViewOptions& o);

// Sets the process's memory budget from --max-memory-mb (OptionError for a bad value).
void apply_memory_budget(const SceneOptions& o);
// The files named on the command line that a command reads: the scene unless it is a builtin.
std::vector<std::string> scene_input_paths(const SceneOptions& o);
// OptionError("--device") when a device was asked for but `backend` has none to choose (TBB).
void check_device_option(const SceneOptions& o, const std::string& backend);
// Checks the memory budget for an image of the view's size at `bytes_per_pixel` (the pixels
// and everything a command keeps per pixel), before any of it is allocated.
void require_image_memory(const ViewOptions& v, std::uint64_t bytes_per_pixel);

// Loads o.scene and applies --normals (OptionError for a bad value, before anything is read).
Scene load_scene_with_progress(const SceneOptions& o);
// The pipeline options, with the feature mask that --features asks for on this scene.
PipelineOptions pipeline_options(const SceneOptions& o, const Scene& scene);
BackendOptions backend_options(const SceneOptions& o);
// The accuracy settings a run used, for --stats-json: the intersection tests read back from the
// kernel's feature mask, the offset mode and samples from its frame.
nlohmann::json accuracy_json(std::uint32_t features, const OctFrame& frame);
// The scene's camera (or the default framing) with the command-line overrides applied.
Camera resolve_camera(const Scene& scene, const ViewOptions& v);
// The frame of the resolved camera with the path limits, samples and offset mode of v;
// OptionError("--max-bounces") past OCT_MAX_BOUNCES_LIMIT, "--spp" or "--offset" for a bad value.
FrameParams make_view_frame(const Scene& scene, const ViewOptions& v);
// The same for a given camera and lights (the viewer's, which the user moves); v's eye, target,
// up and fov are not read.
FrameParams make_camera_frame(const Scene& scene, const Camera& camera,
                              const std::vector<PointLight>& lights, const ViewOptions& v);

}  // namespace octrace::cli
