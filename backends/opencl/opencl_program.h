// OpenCL programs: one context per device for the whole process, the build options of each
// variant, the compile with its build log, and the program cache keyed by source hash and variant.
#pragma once

#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <tuple>

#include "opencl_devices.h"
#include "opencl_handles.h"

namespace octrace::opencl_detail {

// (source hash, layout, traversal, features): one cached program each.
using ProgramKey = std::tuple<std::string, std::uint32_t, std::uint32_t, std::uint32_t>;
// The layout, traversal or feature mask of the unspecialised program.
constexpr std::uint32_t kGeneric = 0xffffffffu;

// One context per device for the whole process, so that programs built for one backend instance
// serve every later one. The contexts and programs are deliberately never released: they live
// until the process exits, and releasing them from static destructors races the ICD loader's own
// teardown.
struct DeviceContext {
  cl_device_id device = nullptr;
  cl_context context = nullptr;
  std::string label;
  bool correctly_rounded_div_sqrt = false;
  cl_ulong max_alloc = 0;
  std::mutex mutex;
  std::map<ProgramKey, cl_program> programs;
};

// The context of e's device, created on first use.
DeviceContext& device_context(const DeviceEntry& e);

// The options of one variant: kGeneric leaves that part of it to the scene info at run time.
std::string build_options(const DeviceContext& dc, std::uint32_t layout, std::uint32_t traversal,
                          std::uint32_t features);

// Compiles source for the context's device; throws Error with the options and the whole log.
// origin names the source in that message.
Program compile(DeviceContext& dc, const std::string& source, const std::string& options,
                const std::string& origin, std::string* log_out = nullptr);

// The program of the current kernel source (opencl_internal::kernel_source()) for one variant,
// built on first request.
cl_program cached_program(DeviceContext& dc, std::uint32_t layout, std::uint32_t traversal,
                          std::uint32_t features);

}  // namespace octrace::opencl_detail
