// Kernels and their arguments: creation by name, checked clSetKernelArg, and the argument indices
// of oct_render and oct_trace, which follow kernel/entry.cl.
#pragma once

#include "octrace/kernel_types.h"
#include "opencl_handles.h"

namespace octrace::opencl_detail {

Kernel create_kernel(cl_program p, const char* name);

// clSetKernelArg; a failure names the kernel, the index and what the argument is.
void set_arg(cl_kernel k, cl_uint index, std::size_t size, const void* value, const char* kname,
             const char* what);
void set_mem_arg(cl_kernel k, cl_uint index, const Mem& m, const char* kname, const char* what);

// Kernel argument indices, in entry.cl's order: OCT_ALL_BUFFERS, the scene info, then per call.
// clang-format would indent the entries after the X-macro as a continuation line.
// clang-format off
enum : cl_uint {
#define OCT_X_ARG_INDEX(type, name) kArg_##name,
  OCT_ALL_BUFFERS(OCT_X_ARG_INDEX)
#undef OCT_X_ARG_INDEX
  kArgInfo,
  kArgCall0,  // render: frame; trace: rays
  kArgCall1,  // render: pixels; trace: hits
};
// clang-format on

}  // namespace octrace::opencl_detail
