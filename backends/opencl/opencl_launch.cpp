#include "opencl_launch.h"

#include <fmt/format.h>

namespace octrace::opencl_detail {

Kernel create_kernel(cl_program p, const char* name) {
  cl_int status = CL_SUCCESS;
  Kernel k(clCreateKernel(p, name, &status));
  check(status, fmt::format("clCreateKernel({})", name));
  return k;
}

void set_arg(cl_kernel k, cl_uint index, std::size_t size, const void* value, const char* kname,
             const char* what) {
  check(clSetKernelArg(k, index, size, value),
        fmt::format("clSetKernelArg({} argument {}: {})", kname, index, what));
}

void set_mem_arg(cl_kernel k, cl_uint index, const Mem& m, const char* kname, const char* what) {
  cl_mem raw = m.get();
  set_arg(k, index, sizeof(cl_mem), &raw, kname, what);
}

}  // namespace octrace::opencl_detail
