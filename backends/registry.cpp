// The one place that creates backends by name. Each compiled backend has an #if arm; the order of
// backend_statuses() is the order `auto` prefers: cuda, opencl, tbb (docs/backends.md).
#include "octrace/registry.h"

#include <fmt/format.h>

#include "octrace/error.h"
#include "tbb_backend.h"
#if OCTRACE_HAVE_OPENCL
#include "opencl_backend.h"
#endif
#if OCTRACE_HAVE_CUDA
#include "cuda_backend.h"
#endif

namespace octrace {

std::vector<BackendStatus> backend_statuses(const BackendOptions& opts) {
  std::vector<BackendStatus> out;
#if OCTRACE_HAVE_CUDA
  out.push_back(cuda_backend_status(opts));
#else
  out.push_back({"cuda", false, false, "not compiled in (nvcc was not found when this was built)"});
#endif
#if OCTRACE_HAVE_OPENCL
  out.push_back(opencl_backend_status(opts));
#else
  out.push_back(
      {"opencl", false, false, "not compiled in (OpenCL headers and ICD loader were not found)"});
#endif
  out.push_back(tbb_backend_status(opts));
  return out;
}

std::unique_ptr<Backend> create_backend(const std::string& name, const BackendOptions& opts) {
  if (name == "auto") {
    for (const auto& s : backend_statuses(opts))
      if (s.usable) return create_backend(s.name, opts);
    throw BackendUnavailable("no usable backend");
  }
  if (name == "tbb") return make_tbb_backend(opts);
  if (name == "opencl") {
#if OCTRACE_HAVE_OPENCL
    return make_opencl_backend(opts);
#else
    throw BackendUnavailable(
        "opencl: not compiled in (OpenCL headers and ICD loader were not found when this was "
        "built)");
#endif
  }
  if (name == "cuda") {
#if OCTRACE_HAVE_CUDA
    return make_cuda_backend(opts);
#else
    throw BackendUnavailable("cuda: not compiled in (nvcc was not found when this was built)");
#endif
  }
  throw OptionError("--backend",
                    fmt::format("unknown backend '{}': expected tbb, opencl, cuda or auto", name));
}

std::vector<std::string> backend_info_lines() {
  std::vector<std::string> lines;
#if OCTRACE_HAVE_OPENCL
  for (auto& l : opencl_info_lines()) lines.push_back(std::move(l));
#else
  lines.push_back("OpenCL: not compiled in");
#endif
#if OCTRACE_HAVE_CUDA
  for (auto& l : cuda_info_lines()) lines.push_back(std::move(l));
#else
  lines.push_back("CUDA: not compiled in");
#endif
  return lines;
}

}  // namespace octrace
