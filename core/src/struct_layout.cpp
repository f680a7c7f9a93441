#include "octrace/struct_layout.h"

#include <cstddef>

#include "octrace/host_kernel.h"

namespace octrace {

std::vector<std::uint32_t> host_struct_layout() {
  std::vector<std::uint32_t> v;
#define OCT_X_HOST_SIZE(T) v.push_back(static_cast<std::uint32_t>(sizeof(T)));
  OCT_PROBE_STRUCTS(OCT_X_HOST_SIZE)
#undef OCT_X_HOST_SIZE
#define OCT_X_HOST_OFFSET(T, f) v.push_back(static_cast<std::uint32_t>(offsetof(T, f)));
  OCT_PROBE_FIELDS(OCT_X_HOST_OFFSET)
#undef OCT_X_HOST_OFFSET
  return v;
}

}  // namespace octrace
