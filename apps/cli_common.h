// Options and steps shared by the octrace subcommands.
#pragma once

#include <CLI/CLI.hpp>
#include <optional>
#include <string>
#include <vector>

#include "octrace/octrace.h"
#include "octrace/pipeline.h"
#include "octrace/registry.h"
#include "octrace/scene.h"

namespace octrace::cli {

struct SceneOptions {
  std::string scene = "builtin:default";
  std::string layout = "sparse";
  std::string traversal = "ordered";
  int max_depth = 6;
  int max_prims_per_leaf = 12;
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
// Checks the memory budget for an image of the view's size at `bytes_per_pixel` (the pixels
// and everything a command keeps per pixel), before any of it is allocated.
void require_image_memory(const ViewOptions& v, std::uint64_t bytes_per_pixel);

// The options as the library's settings and view (octrace/octrace.h), which the commands run
// through, so that the tool and the library cannot drift. to_view parses --eye, --target and
// --up (OptionError naming the option).
api::Settings to_settings(const SceneOptions& o);
api::View to_view(const ViewOptions& v);

// Loads o.scene and applies --normals (OptionError for a bad value, before anything is read).
api::Scene load_scene_with_progress(const SceneOptions& o);
// The pipeline options, with the feature mask that --features asks for on this scene.
PipelineOptions pipeline_options(const SceneOptions& o, const Scene& scene);
BackendOptions backend_options(const SceneOptions& o);
// The frame of the resolved camera with the path limits, samples and offset mode of v;
// OptionError("--max-bounces") past OCT_MAX_BOUNCES_LIMIT, "--spp" or "--offset" for a bad value.
FrameParams make_view_frame(const Scene& scene, const ViewOptions& v);
}  // namespace octrace::cli
