// Memory for large buffers that are written once, right after they are allocated: the octree
// build's scratch and its output.
//
// Why: every 4 KiB page a process touches for the first time costs a page fault, and on some
// machines (virtual machines most of all) a fault costs tens of microseconds, so filling a fresh
// 8 MiB buffer can take longer than computing what goes into it. On Linux both helpers ask for
// transparent huge pages (one fault per 2 MiB, as Embree's allocator does) and prefault what
// cannot be huge in one system call. Elsewhere they are plain allocation and a no-op. Neither
// changes what the memory holds.
#pragma once

#include <cstddef>
#include <memory_resource>

namespace octrace {

// Blocks of 2 MiB-aligned memory with the huge-page hint, for a std::pmr::monotonic_buffer_resource
// to carve up; small blocks, and every block off Linux, come from operator new.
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

}  // namespace octrace
