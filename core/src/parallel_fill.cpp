// touch_pages (parallel_fill.h): the first write to every page of a fresh buffer, on TBB's threads.
#include "parallel_fill.h"

namespace octrace {

void touch_pages(void* data, std::size_t bytes) {
  constexpr std::size_t kPage = 4096;
  // Below this the loop is not worth TBB's start-up.
  constexpr std::size_t kMinBytes = std::size_t{256} << 10;
  if (data == nullptr || bytes < kMinBytes) return;
  auto* const base = static_cast<volatile unsigned char*>(data);
  for_blocks((bytes + kPage - 1) / kPage, [&](std::size_t page) { base[page * kPage] = 0; }, 32);
}

}  // namespace octrace
