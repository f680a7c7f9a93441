// TBB runs the shared kernel as host C++, so its compat is the host's (core/include/octrace/
// kernel_compat_host.h): no qualifiers, a 16-byte aligned float4, <cmath> scalars.
#pragma once

#include "octrace/kernel_compat_host.h"
