// Creating backends by name; implemented in backends/registry.cpp, the one place that knows which
// backends were compiled in.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "octrace/backend.h"

namespace octrace {

struct BackendOptions {
  std::string device;                 // --device: index or name substring (OpenCL, CUDA)
  unsigned block_x = 8, block_y = 8;  // CUDA block / TBB tile size (Annex C)
};

struct BackendStatus {
  std::string name;
  bool compiled = false;
  bool usable = false;
  std::string detail;  // device description when usable, the reason when not
};

// Backends in the order `auto` prefers them: cuda, opencl, tbb.
std::vector<BackendStatus> backend_statuses(const BackendOptions& opts = {});

// name is tbb, opencl, cuda or auto. Throws BackendUnavailable with the reason when the backend
// is not compiled in or has no usable device, OptionError("--backend") for an unknown name.
std::unique_ptr<Backend> create_backend(const std::string& name, const BackendOptions& opts = {});

// Extra lines for `octrace info` (OpenCL platforms and devices, CUDA devices).
std::vector<std::string> backend_info_lines();

}  // namespace octrace
