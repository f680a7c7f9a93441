// The shared device structs (core/kernel/types.h) and constants as the host sees them.
#pragma once

#include "octrace/kernel_compat_host.h"

#include "kernel/types.h"
#include "kernel/features.h"
#include "kernel/buffers.h"
