// The host-side storage of the prepared scene's and the packed layout's buffers (PreparedScene,
// PackedLayout): a std::vector whose memory comes from octrace's cached huge-page blocks
// (core/src/fresh_memory.h) instead of the C library's heap.
//
// Why: a build fills these buffers right after allocating them, and whether the C library hands
// back pages that are still mapped depends on the state of its heap, so the same build of the
// same scene took 1.2 or 2.1 ms (the teapot, docs/benchmarks.md) from one run of a program to the
// next: the difference was page faults, about 10 us each on the development VM. Blocks freed here
// are kept for the next build (a benchmark's repeats, an animation's scenes), and large ones are
// asked for as transparent huge pages (one fault per 2 MiB, as Embree's allocator does).
#pragma once

#include <cstddef>
#include <new>
#include <vector>

namespace octrace {

// Memory of at least `bytes` bytes, aligned to 64, from the cached blocks; throws std::bad_alloc.
void* host_buffer_allocate(std::size_t bytes);
// Gives back what host_buffer_allocate returned for the same `bytes`.
void host_buffer_deallocate(void* p, std::size_t bytes) noexcept;

template <class T>
struct HostBufferAllocator {
  static_assert(alignof(T) <= 64, "host buffers are aligned to 64 bytes");
  using value_type = T;
  HostBufferAllocator() = default;
  template <class U>
  HostBufferAllocator(const HostBufferAllocator<U>&) noexcept {}
  T* allocate(std::size_t n) {
    if (n > static_cast<std::size_t>(-1) / sizeof(T)) throw std::bad_array_new_length();
    return static_cast<T*>(host_buffer_allocate(n * sizeof(T)));
  }
  void deallocate(T* p, std::size_t n) noexcept { host_buffer_deallocate(p, n * sizeof(T)); }
  template <class U>
  bool operator==(const HostBufferAllocator<U>&) const noexcept {
    return true;
  }
};

template <class T>
using HostBuffer = std::vector<T, HostBufferAllocator<T>>;

}  // namespace octrace
