// Filling large host buffers right after allocating them (prepare_scene, the sparse packing):
// memory whose pages are faulted in at once (fresh_memory.h), and a loop that TBB spreads over its
// threads when the buffer is large enough to pay for them. Each index writes only its own
// elements, so what a buffer holds does not depend on the split or the thread count.
#pragma once

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cstddef>
#include <vector>

#include "fresh_memory.h"

namespace octrace {

// A vector of n value-initialised elements on prefaulted pages, for for_blocks to overwrite.
template <class T>
std::vector<T> sized_for_filling(std::size_t n) {
  std::vector<T> v = for_filling<T>(n);
  v.resize(n);
  return v;
}

// Below this many indices a loop runs on the calling thread.
inline constexpr std::size_t kFillGrain = 8192;

// Runs body(begin, end) over consecutive ranges covering [0, n), of at least kFillGrain indices
// each, on TBB's threads (or on this one when n is small).
template <class F>
void for_ranges(std::size_t n, const F& body) {
  if (n < 2 * kFillGrain) {
    if (n > 0) body(std::size_t{0}, n);
    return;
  }
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, kFillGrain),
                    [&](const tbb::blocked_range<std::size_t>& r) { body(r.begin(), r.end()); });
}

// Runs f(i) for every i in [0, n), as for_ranges splits it.
template <class F>
void for_blocks(std::size_t n, const F& f) {
  for_ranges(n, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) f(i);
  });
}

}  // namespace octrace
