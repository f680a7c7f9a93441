// Uploading a prepared scene to a backend and tracing rays on it, the two steps most trace tests
// take together. Header-only, for tests that link octrace_backends.
#pragma once

#include <vector>

#include "octrace/backend.h"
#include "octrace/prepared_scene.h"

namespace octrace::test {

// The backend's hit for each ray of `rays` against `scene`, uploaded for this call.
inline std::vector<OctHit> trace_on(Backend& backend, const PreparedScene& scene,
                                    const std::vector<OctRay>& rays) {
  auto ds = backend.upload(scene);
  std::vector<OctHit> hits;
  backend.trace(*ds, rays, hits);
  return hits;
}

}  // namespace octrace::test
