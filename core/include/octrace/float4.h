// The host's float4: four floats, 16-byte aligned, the bytes of OpenCL's and CUDA's built-in
// float4 (the probe test compares them). In namespace octrace, so that no app, test or bench file
// gets a global float4 that could clash with a device compiler's.
#pragma once

namespace octrace {

struct alignas(16) float4 {
  float x, y, z, w;
};

}  // namespace octrace
