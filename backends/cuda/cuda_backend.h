// The CUDA backend (DESIGN.md section 5): the shared kernel compiled by nvcc into one variant per
// layout x feature mask, the scene resident in device memory from upload() on, one thread per
// pixel in block_x x block_y blocks (8x8 by default, thesis Annex C).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "octrace/backend.h"
#include "octrace/registry.h"

namespace octrace {

// Throws BackendUnavailable("cuda: compiled, but no CUDA device: <reason>") when the runtime finds
// no usable device (no driver, no GPU, initialisation failure), OptionError("--block") for a block
// shape the device cannot launch and OptionError("--device") when opts.device matches no device.
std::unique_ptr<Backend> make_cuda_backend(const BackendOptions& opts);

// compiled is always true; usable with the chosen device's description, or not with the reason.
BackendStatus cuda_backend_status(const BackendOptions& opts);

// For `octrace info`: one line per device (name, SMs, memory, compute capability) after a summary
// line with the driver and runtime versions, or the reason there is none.
std::vector<std::string> cuda_info_lines();

}  // namespace octrace
