// TBB runs the shared kernel as host C++, so its compat is the host's (core/include/octrace/
// kernel_compat_host.h): no qualifiers, octrace::float4, <cmath> scalars. The entry file includes
// the kernel inside namespace octrace.
#pragma once

#include "octrace/kernel_compat_host.h"
