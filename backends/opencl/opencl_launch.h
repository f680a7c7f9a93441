// Kernels and how they are launched: creation by name, checked clSetKernelArg, the argument
// indices of oct_render and oct_trace (which follow kernel/entry.cl), and the work-group shape of
// every launch.
#pragma once

#include <array>
#include <cstddef>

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
  kArgCall2,  // trace: ray count
};
// clang-format on

// What one device allows for any work-group (clGetDeviceInfo).
struct DeviceLimits {
  std::size_t max_work_group = 1;                 // CL_DEVICE_MAX_WORK_GROUP_SIZE
  std::array<std::size_t, 3> max_items{1, 1, 1};  // CL_DEVICE_MAX_WORK_ITEM_SIZES
  bool cpu = false;                               // CL_DEVICE_TYPE_CPU
};
DeviceLimits device_limits(cl_device_id d);

// What one compiled kernel allows and needs on a device (clGetKernelWorkGroupInfo).
struct KernelLimits {
  std::size_t work_group_size = 1;     // CL_KERNEL_WORK_GROUP_SIZE
  std::size_t preferred_multiple = 1;  // CL_KERNEL_PREFERRED_WORK_GROUP_SIZE_MULTIPLE
  cl_ulong private_bytes = 0;          // CL_KERNEL_PRIVATE_MEM_SIZE, per work-item
};
KernelLimits kernel_limits(cl_kernel k, cl_device_id d);

// Every launch passes an explicit local size. Left to the driver, PoCL makes one work-group of
// the whole range when it can (3,000 rays: one group of 3,000), and on a CPU device a work-group
// runs on one worker thread whose stack holds the private memory of all its work-items: 3,000
// BFS queues of 4 KiB overflow an 8 MiB stack (issue 7).
//
// oct_trace: one dimension of 64 work-items, or fewer where the kernel or device allows fewer.
// 64 is the thesis's 8x8 block as one row and the CUDA backend's trace block, a multiple of
// PoCL's preferred multiple (8), of an NVIDIA warp (32) and of an AMD wavefront (64), and keeps a
// PoCL group's private memory near 256 KiB.
std::size_t trace_local_size(const KernelLimits& k, const DeviceLimits& d);

// oct_render: the block of --block (8x8 by default, the thesis's Annex C), its larger side halved
// until it fits the kernel's and the device's limits and, on a CPU device, kCpuGroupPrivateBytes.
std::array<std::size_t, 2> render_local_size(std::size_t block_x, std::size_t block_y,
                                             const KernelLimits& k, const DeviceLimits& d);

// On a CPU device the private memory that CL_KERNEL_PRIVATE_MEM_SIZE reports for one work-group
// must fit this many bytes, so that an ambitious --block cannot bring the overflow back. PoCL 3.1
// reports 1,024 bytes per work-item for kernels whose BFS queue alone takes 4 KiB, so the report
// is a lower bound; this budget allows those kernels 256 work-items, an eighth of the ~2,000 at
// which PoCL's 8 MiB worker stack overflowed (groups of 1,024 and 1,536 still ran).
constexpr cl_ulong kCpuGroupPrivateBytes = 256u << 10;

// n rounded up to a multiple of m (m > 0): the global size of a launch whose work-items past n
// return at once (entry.cl checks the ray count, the shared render body the frame size).
std::size_t round_up(std::size_t n, std::size_t m);

}  // namespace octrace::opencl_detail
