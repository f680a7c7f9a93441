// The TBB backend: the reference backend, always built. Runs the shared kernel as host C++.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "octrace/backend.h"
#include "octrace/registry.h"

namespace octrace {

std::unique_ptr<Backend> make_tbb_backend(const BackendOptions& opts);
BackendStatus tbb_backend_status(const BackendOptions& opts);

}  // namespace octrace
