#include "fresh_memory.h"

#include <algorithm>
#include <bit>
#include <cstdint>
#include <mutex>
#include <new>

#include "octrace/host_buffer.h"

#if defined(__linux__)
#include <sys/mman.h>
#include <unistd.h>
#endif

namespace octrace {

namespace {

constexpr std::size_t kHugePage = std::size_t{2} << 20;

// Below this a buffer gains too little from either hint to pay for the system calls.
constexpr std::size_t kMinHintBytes = std::size_t{256} << 10;

#if defined(__linux__)
// A block's real mapping, kept in front of it: the block is aligned to kHugePage inside a larger
// mapping.
struct MappedHeader {
  void* base;
  std::size_t length;
};

// Blocks given back, kept mapped for the next allocation instead of unmapped: a build's lists are
// freed when it ends, and the next build (a benchmark's repeats, an animation's frames, the next
// scene) would otherwise map, fault in and zero the same memory again. On the development VM
// that was a fifth of a small scene's build (the teapot's: 2 MiB zeroed per block, plus the
// mapping and unmapping). At most kCacheBlocks blocks and kCacheBytes in all are kept; what does
// not fit is unmapped as before. What a reused block holds is whatever its last user wrote, which
// is fine for the callers' lists, which write every element before reading it (ScratchArray), and
// for the monotonic arena, whose objects are constructed.
constexpr std::size_t kCacheBlocks = 16;
constexpr std::size_t kCacheBytes = std::size_t{64} << 20;

struct CachedBlock {
  void* block = nullptr;
  std::size_t body = 0;  // usable bytes from block on, a multiple of kHugePage
};

class BlockCache {
 public:
  // A cached block of at least `body` bytes (the smallest such), or nullptr.
  void* take(std::size_t body) {
    const std::lock_guard<std::mutex> lock(mutex_);
    std::size_t best = count_;
    for (std::size_t i = 0; i < count_; ++i)
      if (blocks_[i].body >= body && (best == count_ || blocks_[i].body < blocks_[best].body))
        best = i;
    if (best == count_) return nullptr;
    void* block = blocks_[best].block;
    bytes_ -= blocks_[best].body;
    blocks_[best] = blocks_[--count_];
    return block;
  }
  // Keeps the block if there is room; false if the caller must unmap it.
  bool give(void* block, std::size_t body) {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (count_ == kCacheBlocks || bytes_ + body > kCacheBytes) return false;
    blocks_[count_++] = CachedBlock{block, body};
    bytes_ += body;
    return true;
  }

 private:
  std::mutex mutex_;
  CachedBlock blocks_[kCacheBlocks];
  std::size_t count_ = 0, bytes_ = 0;
};

// Never destroyed: blocks freed during static destruction still find it, and the process's exit
// releases what it holds.
BlockCache& block_cache() {
  static BlockCache* const cache = new BlockCache;
  return *cache;
}

std::size_t huge_body(std::size_t bytes) { return (bytes + kHugePage - 1) / kHugePage * kHugePage; }
#endif

// The same for the blocks below kMinHintBytes, which come from operator new: glibc gives the top
// of its heap back to the system when a build frees them, and the next build faulted the same
// pages in again, 4 KiB at a time (the 948-triangle bunny: 53 faults per build, about 10 us each
// on the development VM, as long as the rest of its build). Blocks are rounded up to powers of
// two from 4 KiB, all aligned to kSmallAlign, and up to kSmallPerClass of each size are kept
// (4 MiB at most).
constexpr std::size_t kSmallAlign = 64;
constexpr int kSmallMinLog = 12;
constexpr int kSmallClasses = 7;  // 4 KiB .. 256 KiB
constexpr std::size_t kSmallPerClass = 8;
static_assert((std::size_t{1} << (kSmallMinLog + kSmallClasses - 1)) >= kMinHintBytes);

int small_class(std::size_t bytes) {
  return std::max(static_cast<int>(std::bit_width(std::max<std::size_t>(bytes, 1) - 1)),
                  kSmallMinLog) -
         kSmallMinLog;
}

class SmallCache {
 public:
  void* take(int c) {
    const std::lock_guard<std::mutex> lock(mutex_);
    return count_[c] == 0 ? nullptr : blocks_[c][--count_[c]];
  }
  bool give(int c, void* p) {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (count_[c] == kSmallPerClass) return false;
    blocks_[c][count_[c]++] = p;
    return true;
  }

 private:
  std::mutex mutex_;
  void* blocks_[kSmallClasses][kSmallPerClass] = {};
  std::size_t count_[kSmallClasses] = {};
};

SmallCache& small_cache() {
  static SmallCache* const cache = new SmallCache;
  return *cache;
}

}  // namespace

void* HugePageResource::do_allocate(std::size_t bytes, std::size_t alignment) {
#if defined(__linux__)
  if (bytes >= kMinHintBytes && alignment <= kHugePage) {
    // Room for the header page in front, the block rounded up to whole huge pages, and the slack
    // that lets it start on a huge-page boundary.
    const std::size_t body = huge_body(bytes);
    if (void* cached = block_cache().take(body)) return cached;
    const std::size_t page = static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
    const std::size_t length = body + kHugePage + page;
    void* base = mmap(nullptr, length, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (base == MAP_FAILED) throw std::bad_alloc();
    auto start = reinterpret_cast<std::uintptr_t>(base) + page;
    start = (start + kHugePage - 1) / kHugePage * kHugePage;
    void* block = reinterpret_cast<void*>(start);
#if defined(MADV_HUGEPAGE)
    madvise(block, body, MADV_HUGEPAGE);
#endif
    static_cast<MappedHeader*>(block)[-1] = MappedHeader{base, length};
    return block;
  }
#endif
  if (bytes < kMinHintBytes && alignment <= kSmallAlign) {
    const int c = small_class(bytes);
    if (void* cached = small_cache().take(c)) return cached;
    return ::operator new (std::size_t{1} << (kSmallMinLog + c), std::align_val_t(kSmallAlign));
  }
  return ::operator new(bytes, std::align_val_t(alignment));
}

void HugePageResource::do_deallocate(void* p, std::size_t bytes, std::size_t alignment) {
#if defined(__linux__)
  // do_allocate mapped every block of this size and alignment itself.
  if (bytes >= kMinHintBytes && alignment <= kHugePage) {
    const MappedHeader h = static_cast<MappedHeader*>(p)[-1];
    // The header records the mapping; the usable body runs from p to its end, less the slack.
    const std::size_t body =
        h.length - static_cast<std::size_t>(static_cast<char*>(p) - static_cast<char*>(h.base));
    if (block_cache().give(p, body / kHugePage * kHugePage)) return;
    munmap(h.base, h.length);
    return;
  }
#endif
  // Unsized: clang does not declare the sized form without -fsized-deallocation.
  if (bytes < kMinHintBytes && alignment <= kSmallAlign) {
    if (!small_cache().give(small_class(bytes), p))
      ::operator delete(p, std::align_val_t(kSmallAlign));
    return;
  }
  ::operator delete(p, std::align_val_t(alignment));
}

void prepare_for_writing(void* data, std::size_t bytes) {
#if defined(__linux__)
  if (data == nullptr || bytes < kMinHintBytes) return;
  const auto begin = reinterpret_cast<std::uintptr_t>(data), end = begin + bytes;
#if defined(MADV_HUGEPAGE)
  const std::uintptr_t huge_begin = (begin + kHugePage - 1) / kHugePage * kHugePage;
  const std::uintptr_t huge_end = end / kHugePage * kHugePage;
  if (huge_end > huge_begin)
    madvise(reinterpret_cast<void*>(huge_begin), huge_end - huge_begin, MADV_HUGEPAGE);
#endif
#if defined(MADV_POPULATE_WRITE)
  // The pages that hold the first and last bytes belong to the same allocation's mapping, so the
  // rounded range is mapped; populating pages that are already present changes nothing.
  const std::uintptr_t page = static_cast<std::uintptr_t>(sysconf(_SC_PAGESIZE));
  const std::uintptr_t first = begin / page * page, last = (end + page - 1) / page * page;
  madvise(reinterpret_cast<void*>(first), last - first, MADV_POPULATE_WRITE);
#endif
#else
  (void)data;
  (void)bytes;
#endif
}

namespace {
// Never destroyed, like the caches: host buffers freed during static destruction still find it.
HugePageResource& host_buffer_memory() {
  static HugePageResource* const memory = new HugePageResource;
  return *memory;
}
constexpr std::size_t kHostBufferAlign = 64;
}  // namespace

void* host_buffer_allocate(std::size_t bytes) {
  return host_buffer_memory().allocate(std::max<std::size_t>(bytes, 1), kHostBufferAlign);
}

void host_buffer_deallocate(void* p, std::size_t bytes) noexcept {
  if (p != nullptr)
    host_buffer_memory().deallocate(p, std::max<std::size_t>(bytes, 1), kHostBufferAlign);
}

}  // namespace octrace
