// The shared device structs, constants and buffer list (core/kernel/base/, and each layout's
// octree/<layout>/format.h) as the host sees them: in namespace octrace. The kernel dialect's
// macros that those headers use are defined only while they are read and restored afterwards, so
// a file that includes this header gets the OCT_* constants and X-macro lists but no oct_* macro,
// no float4 and no kernel type in the global namespace.
#pragma once

#include <cstddef>
#include <cstdint>

#include "octrace/float4.h"

#pragma push_macro("OCT_STATIC_ASSERT")
#pragma push_macro("oct_global")
#undef OCT_STATIC_ASSERT
#undef oct_global
#define OCT_STATIC_ASSERT(cond, name) static_assert(cond, #name)
#define oct_global

namespace octrace {
using std::int32_t;
using std::uint32_t;
// clang-format off
#include "kernel/base/shared_types.h"
#include "kernel/base/feature_bits.h"
#include "kernel/base/buffer_list.h"
#include "kernel/base/kernel_globals.h"
// clang-format on
}  // namespace octrace

#pragma pop_macro("oct_global")
#pragma pop_macro("OCT_STATIC_ASSERT")
