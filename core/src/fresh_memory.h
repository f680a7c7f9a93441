// Memory for large buffers that are written once, right after they are allocated: the octree
// build's scratch and its output.
//
// Why: every 4 KiB page a process touches for the first time costs a page fault, and on some
// machines (virtual machines most of all) a fault costs tens of microseconds, so filling a fresh
// 8 MiB buffer can take longer than computing what goes into it. On Linux, HugePageResource and
// prepare_for_writing ask for transparent huge pages (one fault per 2 MiB, as Embree's allocator
// does) and prefault what cannot be huge in one system call; elsewhere they are plain allocation
// and a no-op. Neither changes what the memory holds. ScratchArray is an array on such memory.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstring>
#include <memory_resource>
#include <type_traits>
#include <utility>
#include <vector>

namespace octrace {

// Blocks of 2 MiB-aligned memory with the huge-page hint, for a std::pmr::monotonic_buffer_resource
// to carve up; small blocks, and every block off Linux, come from operator new. Freed blocks are
// kept, process-wide and up to a bound, for the next allocation (fresh_memory.cpp), so a block may
// hold a previous user's bytes.
class HugePageResource final : public std::pmr::memory_resource {
 private:
  void* do_allocate(std::size_t bytes, std::size_t alignment) override;
  void do_deallocate(void* p, std::size_t bytes, std::size_t alignment) override;
  bool do_is_equal(const std::pmr::memory_resource& other) const noexcept override {
    return this == &other;
  }
};

// Hints that [data, data + bytes), which the caller is about to write in full, be backed by huge
// pages where it can be, and faults it in now, in one call, instead of page by page. For buffers
// the caller does not allocate itself (a std::vector's storage after reserve).
void prepare_for_writing(void* data, std::size_t bytes);

// An array for large lists whose elements are written before they are read: sizing it does not
// zero them (zeroing the octree build's lists showed in its profile), and it takes its memory
// straight from a resource (a HugePageResource), which it gives back when it grows or goes. Its
// first capacity is generous, since memory that is reserved but never touched costs nothing;
// regrowth doubles it.
template <class T>
class ScratchArray {
  static_assert(std::is_trivially_copyable_v<T>);

 public:
  ScratchArray(std::pmr::memory_resource* memory, std::size_t first_capacity)
      : memory_(memory), first_capacity_(std::max<std::size_t>(first_capacity, 1)) {}
  ScratchArray(const ScratchArray&) = delete;
  ScratchArray& operator=(const ScratchArray&) = delete;
  ~ScratchArray() { release(); }

  // Sizes the array to n elements, without keeping the old ones if it has to grow.
  void reset(std::size_t n) {
    if (n > capacity_) {
      release();
      allocate(n);
    }
    size_ = n;
  }
  // Adds n elements at the end, keeping the old ones, and returns the first new one.
  T* extend(std::size_t n) {
    if (size_ + n > capacity_) {
      T* old = data_;
      const std::size_t old_capacity = capacity_;
      allocate(size_ + n);
      if (old != nullptr) {
        std::memcpy(data_, old, size_ * sizeof(T));
        memory_->deallocate(old, old_capacity * sizeof(T), alignof(T));
      }
    }
    size_ += n;
    return data_ + size_ - n;
  }
  std::size_t size() const { return size_; }
  T* data() { return data_; }
  const T* data() const { return data_; }
  T& operator[](std::size_t i) { return data_[i]; }
  const T& operator[](std::size_t i) const { return data_[i]; }
  void swap(ScratchArray& other) noexcept {
    std::swap(memory_, other.memory_);
    std::swap(data_, other.data_);
    std::swap(size_, other.size_);
    std::swap(capacity_, other.capacity_);
    std::swap(first_capacity_, other.first_capacity_);
  }

 private:
  void allocate(std::size_t n) {
    capacity_ = std::max({n, 2 * capacity_, first_capacity_});
    data_ = static_cast<T*>(memory_->allocate(capacity_ * sizeof(T), alignof(T)));
  }
  void release() {
    if (data_ != nullptr) memory_->deallocate(data_, capacity_ * sizeof(T), alignof(T));
    data_ = nullptr;
    capacity_ = 0;
  }

  std::pmr::memory_resource* memory_;
  T* data_ = nullptr;
  std::size_t size_ = 0, capacity_ = 0, first_capacity_;
};

}  // namespace octrace
