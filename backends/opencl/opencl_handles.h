// Owners of OpenCL objects: each releases its object when it goes out of scope, so that an
// exception between creation and use leaks nothing.
#pragma once

#include <memory>
#include <type_traits>

#include "opencl_errors.h"

namespace octrace::opencl_detail {

struct MemRelease {
  void operator()(cl_mem m) const { clReleaseMemObject(m); }
};
struct KernelRelease {
  void operator()(cl_kernel k) const { clReleaseKernel(k); }
};
struct QueueRelease {
  void operator()(cl_command_queue q) const { clReleaseCommandQueue(q); }
};
struct ProgramRelease {
  void operator()(cl_program p) const { clReleaseProgram(p); }
};
using Mem = std::unique_ptr<std::remove_pointer_t<cl_mem>, MemRelease>;
using Kernel = std::unique_ptr<std::remove_pointer_t<cl_kernel>, KernelRelease>;
using Queue = std::unique_ptr<std::remove_pointer_t<cl_command_queue>, QueueRelease>;
using Program = std::unique_ptr<std::remove_pointer_t<cl_program>, ProgramRelease>;

}  // namespace octrace::opencl_detail
