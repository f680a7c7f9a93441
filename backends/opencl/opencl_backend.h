// The OpenCL backend (DESIGN.md section 5): the shared kernel, flattened into one OpenCL C 1.2
// source at build time (octrace_embed_kernel, rules in kernel_source.h), built at run time for the
// exact layout and feature mask of each uploaded scene, and run on any OpenCL 1.2 device (PoCL on
// the CPU here).
// backends/registry.cpp calls the three functions in namespace octrace; the rest is for tests.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "kernel_source.h"
#include "octrace/backend.h"
#include "octrace/registry.h"
#include "opencl_errors.h"

namespace octrace {

// Opens the device chosen by opts.device: empty picks the first GPU, else the first device; an
// integer is a global device index across all platforms; anything else is a case-insensitive
// substring of "platform name / device name". Throws BackendUnavailable when no platform or no
// device exists, OptionError("--device") when opts.device names no device.
std::unique_ptr<Backend> make_opencl_backend(const BackendOptions& opts);

// Whether make_opencl_backend(opts) would succeed, with the device or the reason; never throws.
BackendStatus opencl_backend_status(const BackendOptions& opts);

// `octrace info` lines: every platform and device with compute units, global memory, maximum
// allocation, fp64 support and OpenCL C version, then per device the private memory per
// work-item, the work-group limits and the launch shape of oct_render and oct_trace in the
// generic program (which builds it); "OpenCL: no platform installed" when there is none.
std::vector<std::string> opencl_info_lines();

namespace opencl_internal {

// The source the backend builds: the embedded one, unless the environment variable
// OCTRACE_KERNEL_SOURCE_DIR names a source tree, whose headers are then flattened at every
// program request (edit a kernel header, rerun, no rebuild).
KernelSource kernel_source();
KernelSource embedded_kernel_source();
// Flattens <root>/backends/opencl/kernel/entry.cl by the rules of kernel_source.h, as the build
// step did for the embedded text; throws Error naming a missing file or include.
KernelSource flatten_kernel_source(const std::filesystem::path& root);

// Build options of the program specialised for this layout, traversal and feature mask on the
// device of opts (the device decides whether correctly rounded divide and sqrt can be requested).
std::string program_build_options(const BackendOptions& opts, std::uint32_t layout,
                                  std::uint32_t traversal, std::uint32_t features);

// Builds `source` with `options` on the device of opts and discards the program; throws Error
// with the options and the full build log when the build fails. Returns the build log.
std::string build_program(const BackendOptions& opts, const std::string& source,
                          const std::string& options);

// Builds `source` and runs its kernel `kernel(__global const float* in, __global float* out)` on
// one work item; returns out (out_count floats). For numerical probes of the device compiler.
std::vector<float> run_float_kernel(const BackendOptions& opts, const std::string& source,
                                    const std::string& kernel, const std::vector<float>& in,
                                    std::size_t out_count);

// Process-wide program cache counters (all devices).
struct ProgramCacheStats {
  std::uint64_t hits = 0;
  std::uint64_t misses = 0;  // each miss is one clBuildProgram
  double build_ms = 0.0;     // total time spent in clBuildProgram
};
ProgramCacheStats program_cache_stats();

// Lowers the per-buffer allocation limit below CL_DEVICE_MAX_MEM_ALLOC_SIZE, so a test can see a
// refusal without allocating gigabytes; 0 restores the device's limit.
void set_max_alloc_override(std::uint64_t bytes);

}  // namespace opencl_internal
}  // namespace octrace
