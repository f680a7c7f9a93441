// The library API's internals (not installed): what octrace/octrace.h's opaque handles hold, and
// the conversions from its by-name settings to the pipeline's types. The command line tool uses
// these too, so that the CLI and the library share one implementation of each step.
#pragma once

#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <vector>

#include "octrace/backend.h"
#include "octrace/frame_timing.h"
#include "octrace/octrace.h"
#include "octrace/pipeline.h"
#include "octrace/registry.h"
#include "octrace/scene.h"

namespace octrace::api::detail {

struct SceneData {
  std::string spec;
  octrace::Scene scene;
};

struct RendererData {
  explicit RendererData(Scene s) : scene(std::move(s)) {}
  Scene scene;  // keeps the scene alive for the renderer's lifetime
  PipelineOptions popts;
  std::unique_ptr<Backend> backend;  // declared before device_scene, so destroyed after it
  PreparedRun run;  // its prepared buffers may have gone to the backend (Backend::adopt)
  std::unique_ptr<DeviceScene> device_scene;
  double upload_ms = 0.0;
  std::vector<OctPixel> pixels;  // of the last render
  nlohmann::json stats;
  std::uint64_t overflows = 0;
  // One render or trace at a time: a backend's resident scene and buffers are not shared between
  // concurrent calls (Python threads run while the GIL is released).
  std::mutex busy;
};

// A size in MiB as bytes; OptionError(option) unless it is positive and at most 2^30 MiB (1 PiB),
// so that the product cannot wrap around.
std::uint64_t megabytes(const char* option, double mb);

// Settings -> pipeline options, with the feature mask --features asks for on this scene
// (OptionError naming the option for a bad value).
PipelineOptions pipeline_options(const Settings& s, const octrace::Scene& scene);
BackendOptions backend_options(const Settings& s);
// The scene's camera (or the default framing) with the view's overrides applied.
Camera resolve_camera(const octrace::Scene& scene, const View& v);
// The frame of the resolved camera with the path limits, samples and offset mode of v;
// OptionError("--max-bounces") past OCT_MAX_BOUNCES_LIMIT, "--spp" or "--offset" for a bad value.
FrameParams make_view_frame(const octrace::Scene& scene, const View& v);
// The accuracy settings a run used, for --stats-json: the intersection tests read back from the
// kernel's feature mask, the offset mode and samples from its frame.
nlohmann::json accuracy_json(std::uint32_t features, const OctFrame& frame);
// OptionError("--device") when a device was asked for but `backend` has none to choose (TBB).
void check_device_option(const std::string& device, const std::string& backend);

// Renders into d.pixels and fills d.stats (Renderer::render without the conversion to Image).
const std::vector<OctPixel>& render_pixels(RendererData& d, const View& view, int frames,
                                           bool warm_up, const std::function<void(int)>& after);

// The viewer's interop path (docs/viewer.md): whether d's backend renders display pixels into
// memory of its device (Backend::renders_display_to_device), and one frame of `view` rendered so:
// RGBA8 at device_rgba, `bytes` long; d.pixels and d.stats stay as they were.
bool renders_display_to_device(const RendererData& d);
struct DisplayFrame {
  RenderTimings timings;
  RayCounts rays;
};
DisplayFrame render_display(RendererData& d, const View& view, void* device_rgba,
                            std::size_t bytes);

// What the statistics of an image count, summed over its pixels, or over bands of it (the
// distributed render sums the bands' counts that its ranks send).
struct ImageCounts {
  RayCounts rays;
  std::uint64_t pixels = 0, hit_pixels = 0, nodes_visited = 0, prims_tested = 0, overflows = 0;
  void add(const OctPixel& p);
  ImageCounts& operator+=(const ImageCounts& o);
};
ImageCounts count_image(const OctPixel* pixels, std::size_t n);

// The statistics of a rendered image into d.stats, as render_pixels records them: `times` holds one
// entry per timed frame, `counts` those of the image of `frame`.
void record_image_stats(RendererData& d, const View& view, const FrameParams& frame,
                        const FrameTimes& times, const ImageCounts& counts);

// The 8 floats of ray i as an OctRay; Error naming the ray for NaN or infinite values.
OctRay checked_ray(const float* v, std::size_t i);

}  // namespace octrace::api::detail
