// The backend interface (DESIGN.md section 5): upload a prepared scene once, then render frames
// (only the camera and lights cross per frame) or trace ray sets on the resident scene.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "octrace/kernel_types.h"
#include "octrace/prepared_scene.h"

namespace octrace {

// A scene resident on a backend's device. Owned by the caller; destroyed before its backend.
class DeviceScene {
 public:
  virtual ~DeviceScene() = default;
  OctSceneInfo info{};
  std::string variant;  // which compiled kernel variant runs this scene, for stats and tests
};

struct RenderTimings {
  double kernel_ms = 0.0;    // the render or trace call itself
  double transfer_ms = 0.0;  // per-frame uploads and the read-back, when the backend separates them
};

// Every layout and traversal this build knows, as supported_layouts() / supported_traversals()
// bit masks; a backend that runs the whole shared kernel supports all of them.
inline constexpr std::uint32_t kAllLayoutBits = (1u << OCT_LAYOUT_COUNT) - 1u;
inline constexpr std::uint32_t kAllTraversalBits = (1u << OCT_TRAVERSAL_COUNT) - 1u;

// The rays a rendered image traced, by type: the sums of OctPixel.rays_* (each counted by the
// kernel's trace call itself).
struct RayCounts {
  std::uint64_t primary = 0, shadow = 0, reflection = 0, refraction = 0;
  std::uint64_t total() const { return primary + shadow + reflection + refraction; }
  RayCounts& operator+=(const RayCounts& o) {
    primary += o.primary;
    shadow += o.shadow;
    reflection += o.reflection;
    refraction += o.refraction;
    return *this;
  }
};
class Backend {
 public:
  virtual ~Backend() = default;
  virtual std::string name() const = 0;                // "tbb", "opencl", "cuda"
  virtual std::string device_description() const = 0;  // one line, for info and stats
  // Bit (1u << OCT_LAYOUT_x) per supported layout; bit (1u << OCT_TRAVERSAL_x) per traversal.
  virtual std::uint32_t supported_layouts() const = 0;
  virtual std::uint32_t supported_traversals() const = 0;

  // True when the backend's kernels read the sparse layout's leaf corners (octree/sparse/
  // corners.h): TBB's, in its packets and ray by ray, and OpenCL's on a CPU device, in its packets.
  // A scene prepared for any other backend needs none (PipelineOptions::leaf_corners), and its
  // upload leaves them out: CUDA and OpenCL on a GPU trace ray by ray.
  virtual bool reads_leaf_corners() const { return false; }

  virtual std::unique_ptr<DeviceScene> upload(const PreparedScene& scene) = 0;
  // upload, for a caller that no longer needs the buffers: a backend whose device memory is host
  // memory (TBB) keeps them instead of copying them (24 to 30 ms and 15 MB of the bunny's upload
  // on the development VM, most of it faulting in fresh pages). Afterwards `scene` still holds its
  // info and layout_stats, but its buffers may be empty. The default uploads a copy.
  virtual std::unique_ptr<DeviceScene> adopt(PreparedScene&& scene) { return upload(scene); }
  // pixels is resized to width * height, row order, top row first.
  virtual RenderTimings render(DeviceScene& scene, const FrameParams& frame,
                               std::vector<OctPixel>& pixels) = 0;
  virtual RenderTimings trace(DeviceScene& scene, const std::vector<OctRay>& rays,
                              std::vector<OctHit>& hits) = 0;

  // Optional display output (the viewer's CUDA-OpenGL interop, docs/viewer.md): true when
  // render_display can write a frame's display pixels into memory of this backend's device.
  virtual bool renders_display_to_device() const { return false; }
  // Renders `frame` as render() does and writes its display pixels, RGBA8 rows top first (to_srgb8
  // of each colour channel, alpha 255), to `device_rgba`: memory of this backend's device of at
  // least `bytes` = 4 * width * row_count bytes (e.g. an OpenGL pixel buffer mapped into CUDA). The
  // image never crosses to the host; only `rays`, summed on the device, does. The base class
  // throws Error: a backend without the capability has no device memory to offer.
  virtual RenderTimings render_display(DeviceScene& scene, const FrameParams& frame,
                                       void* device_rgba, std::size_t bytes, RayCounts& rays);
  // sizeof / offsetof values as the device compiler lays the shared structs out
  // (core/kernel/entry/probe.h).
  virtual std::vector<std::uint32_t> probe_struct_layout() = 0;
};

RayCounts count_rays(const std::vector<OctPixel>& pixels);

// The pixels a render of `f` writes: width x row_count, the band of image rows first_row ..
// first_row + row_count - 1 (kernel/base/shared_types.h). Error, naming `backend`, for an empty
// image or a band outside it; every backend's render calls it before any kernel runs.
std::size_t band_pixel_count(const OctFrame& f, const char* backend);
// `frame` restricted to row_count rows from first_row (Error when they leave the image): its
// render gives exactly those rows of the whole frame's image, bit for bit.
FrameParams frame_band(const FrameParams& frame, std::uint32_t first_row, std::uint32_t row_count);

// Throws Error when the backend does not support the scene's layout or traversal; every backend's
// upload calls it before any kernel runs.
void check_backend_supports(const Backend& b, const OctSceneInfo& info);

}  // namespace octrace
