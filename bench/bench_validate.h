// Validation the benchmark programs share: an even sample of a frame's primary rays, their exact
// answers from the double-precision reference, and the verdicts of judge_hit on a tracer's hits
// for them (reference.h). A benchmark validates before it times.
#pragma once

#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cstddef>
#include <string>
#include <vector>

#include "octrace/error.h"
#include "octrace/reference.h"

namespace octrace::bench {

// About `want` of a frame's `count` rays, evenly spread over the image: every stride-th, starting
// half a stride in.
struct ReferenceSample {
  std::vector<std::size_t> index;  // into the frame's rays
  std::vector<RefHit> exact;       // the reference's closest(ray) of each
};

inline ReferenceSample reference_sample(const ReferenceTracer& ref, const std::vector<OctRay>& rays,
                                        std::size_t want) {
  ReferenceSample s;
  const std::size_t stride = std::max<std::size_t>(1, rays.size() / std::max<std::size_t>(1, want));
  for (std::size_t i = stride / 2; i < rays.size(); i += stride) s.index.push_back(i);
  s.exact.resize(s.index.size());
  tbb::parallel_for(std::size_t{0}, s.index.size(),
                    [&](std::size_t k) { s.exact[k] = ref.closest(rays[s.index[k]]); });
  return s;
}

struct SampleVerdicts {
  std::size_t judged = 0, ties = 0, mismatches = 0;
  std::string first_mismatch;  // "pixel P hits prim A t T, reference B t U", empty when none
};

// judge_hit of hit_of(i) (an OctHit) for every sampled ray index i.
template <class HitOf>
SampleVerdicts judge_sample(const ReferenceTracer& ref, const std::vector<OctRay>& rays,
                            const ReferenceSample& s, HitOf&& hit_of) {
  SampleVerdicts v;
  for (std::size_t k = 0; k < s.index.size(); ++k) {
    const std::size_t i = s.index[k];
    const OctHit hit = hit_of(i);
    const HitVerdict verdict = judge_hit(ref, rays[i], hit, s.exact[k]);
    v.ties += verdict == HitVerdict::Tie;
    if (verdict == HitVerdict::Mismatch && v.mismatches++ == 0)
      v.first_mismatch = fmt::format("pixel {} hits prim {} t {}, reference {} t {}", i, hit.prim,
                                     hit.t, s.exact[k].prim, s.exact[k].t);
  }
  v.judged = s.index.size();
  return v;
}

// The same, throwing Error("validation failed: WHAT: ...") at any mismatch.
template <class HitOf>
SampleVerdicts require_sample(const std::string& what, const ReferenceTracer& ref,
                              const std::vector<OctRay>& rays, const ReferenceSample& s,
                              HitOf&& hit_of) {
  SampleVerdicts v = judge_sample(ref, rays, s, hit_of);
  if (v.mismatches > 0)
    throw Error(
        fmt::format("validation failed: {}: {} of {} sampled rays differ from the "
                    "reference; first: {}",
                    what, v.mismatches, v.judged, v.first_mismatch));
  return v;
}

}  // namespace octrace::bench
