// Timed frames on a resident scene, and their min / median / max: one implementation for
// `octrace render`, `octrace check` and the benchmarks.
#pragma once

#include <functional>
#include <vector>

#include "octrace/backend.h"

namespace octrace {

struct TimeSummary {
  double min = 0.0, median = 0.0, max = 0.0;
};
TimeSummary summarize_times(std::vector<double> ms);

struct FrameTimes {
  std::vector<double> frame_ms;   // wall time of each render call
  std::vector<double> kernel_ms;  // the backend's own kernel time of each call
};

// Renders `frames` timed frames into `pixels` (no warm-up: callers render one first when they
// want it). `after_frame(i)` runs after frame i, e.g. to draw progress.
FrameTimes time_frames(Backend& backend, DeviceScene& scene, const FrameParams& frame, int frames,
                       std::vector<OctPixel>& pixels,
                       const std::function<void(int)>& after_frame = {});

}  // namespace octrace
