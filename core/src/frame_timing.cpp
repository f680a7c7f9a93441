#include "octrace/frame_timing.h"

#include <algorithm>
#include <chrono>

namespace octrace {

TimeSummary summarize_times(std::vector<double> ms) {
  TimeSummary s;
  if (ms.empty()) return s;
  std::sort(ms.begin(), ms.end());
  const std::size_t n = ms.size();
  s.min = ms.front();
  s.max = ms.back();
  s.median = n % 2 ? ms[n / 2] : 0.5 * (ms[n / 2 - 1] + ms[n / 2]);
  return s;
}

FrameTimes time_frames(Backend& backend, DeviceScene& scene, const FrameParams& frame, int frames,
                       std::vector<OctPixel>& pixels, const std::function<void(int)>& after_frame) {
  FrameTimes t;
  for (int i = 0; i < frames; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    const RenderTimings rt = backend.render(scene, frame, pixels);
    t.frame_ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    t.kernel_ms.push_back(rt.kernel_ms);
    if (after_frame) after_frame(i);
  }
  return t;
}

}  // namespace octrace
