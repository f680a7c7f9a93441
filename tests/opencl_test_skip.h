// The skip every OpenCL-specific test starts with: no usable OpenCL device here, so the test says
// why and skips.
#pragma once

#include <gtest/gtest.h>

#include "octrace/registry.h"
#include "opencl_backend.h"

// Skips the test with the reason when this machine has no usable OpenCL device.
#define OCL_DEVICE_OR_SKIP()                                             \
  do {                                                                   \
    const BackendStatus st_ = opencl_backend_status({});                 \
    if (!st_.usable) GTEST_SKIP() << "no OpenCL device: " << st_.detail; \
  } while (0)
