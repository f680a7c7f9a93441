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
#include "octrace/host_buffer.h"

namespace octrace {

// Writes one byte of every 4 KiB of [data, data + bytes), memory just allocated and not yet
// holding objects, on TBB's threads: on the development VM the first write to a page costs
// microseconds even after prepare_for_writing has faulted it in (the hypervisor maps it then), and
// spread over the threads that cost is shared instead of paid by one zeroing loop.
void touch_pages(void* data, std::size_t bytes);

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

// A buffer of n value-initialised elements on prefaulted and touched pages, for for_blocks to
// overwrite; on the cached blocks of octrace/host_buffer.h, so a build that follows another reuses
// its pages.
template <class T>
HostBuffer<T> sized_for_filling(std::size_t n) {
  HostBuffer<T> v;
  v.reserve(n);
  prepare_for_writing(v.data(), n * sizeof(T));
  touch_pages(v.data(), n * sizeof(T));
  v.resize(n);
  return v;
}

}  // namespace octrace
