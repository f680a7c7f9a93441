// Wall-clock timing in milliseconds, the unit of RenderTimings. It lives in core rather than
// beside the backends because core (pipeline build times, frame timing) and the apps measure time
// the same way, and core never includes a backend header.
#pragma once

#include <chrono>

namespace octrace {

// Monotonic, so that a clock adjustment during a run cannot produce a negative or inflated time.
using SteadyClock = std::chrono::steady_clock;

// Milliseconds from t0 until now.
inline double ms_since(SteadyClock::time_point t0) {
  return std::chrono::duration<double, std::milli>(SteadyClock::now() - t0).count();
}

}  // namespace octrace
