// The shared structs' sizes and field offsets as the host compiler lays them out, in the order of
// core/kernel/entry/probe.h; every backend's probe kernel must report the same values.
#pragma once

#include <cstdint>
#include <vector>

namespace octrace {

std::vector<std::uint32_t> host_struct_layout();

}  // namespace octrace
