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

// Below twice this many indices a buffer's loop runs on the calling thread.
inline constexpr std::size_t kFillGrain = 8192;

// Runs f(i) for every i in [0, n), in ranges of at least `grain` indices on TBB's threads, or on
// this one when n is below 2 * grain. Loops over blocks of work pass a grain of 1.
template <class F>
void for_blocks(std::size_t n, const F& f, std::size_t grain = kFillGrain) {
  if (n < 2 * grain) {
    for (std::size_t i = 0; i < n; ++i) f(i);
    return;
  }
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, grain),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t i = r.begin(); i != r.end(); ++i) f(i);
                    });
}

}  // namespace octrace
