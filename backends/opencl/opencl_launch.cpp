#include "opencl_launch.h"

#include <fmt/format.h>

#include <algorithm>
#include <vector>

#include "opencl_devices.h"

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

DeviceLimits device_limits(cl_device_id d) {
  DeviceLimits l;
  l.max_work_group =
      device_value<std::size_t>(d, CL_DEVICE_MAX_WORK_GROUP_SIZE, "CL_DEVICE_MAX_WORK_GROUP_SIZE");
  const cl_uint dims = device_value<cl_uint>(d, CL_DEVICE_MAX_WORK_ITEM_DIMENSIONS,
                                             "CL_DEVICE_MAX_WORK_ITEM_DIMENSIONS");
  // OpenCL guarantees at least three dimensions; only the first two are used.
  std::vector<std::size_t> items(std::max<cl_uint>(dims, 3), 1);
  check(clGetDeviceInfo(d, CL_DEVICE_MAX_WORK_ITEM_SIZES, dims * sizeof(std::size_t), items.data(),
                        nullptr),
        "clGetDeviceInfo(CL_DEVICE_MAX_WORK_ITEM_SIZES)");
  std::copy_n(items.begin(), 3, l.max_items.begin());
  l.cpu =
      (device_value<cl_device_type>(d, CL_DEVICE_TYPE, "CL_DEVICE_TYPE") & CL_DEVICE_TYPE_CPU) != 0;
  return l;
}

KernelLimits kernel_limits(cl_kernel k, cl_device_id d) {
  KernelLimits l;
  check(clGetKernelWorkGroupInfo(k, d, CL_KERNEL_WORK_GROUP_SIZE, sizeof(l.work_group_size),
                                 &l.work_group_size, nullptr),
        "clGetKernelWorkGroupInfo(CL_KERNEL_WORK_GROUP_SIZE)");
  check(clGetKernelWorkGroupInfo(k, d, CL_KERNEL_PREFERRED_WORK_GROUP_SIZE_MULTIPLE,
                                 sizeof(l.preferred_multiple), &l.preferred_multiple, nullptr),
        "clGetKernelWorkGroupInfo(CL_KERNEL_PREFERRED_WORK_GROUP_SIZE_MULTIPLE)");
  check(clGetKernelWorkGroupInfo(k, d, CL_KERNEL_PRIVATE_MEM_SIZE, sizeof(l.private_bytes),
                                 &l.private_bytes, nullptr),
        "clGetKernelWorkGroupInfo(CL_KERNEL_PRIVATE_MEM_SIZE)");
  l.work_group_size = std::max<std::size_t>(l.work_group_size, 1);
  l.preferred_multiple = std::max<std::size_t>(l.preferred_multiple, 1);
  return l;
}

namespace {

// The most work-items one group of this kernel may have on this device.
std::size_t group_cap(const KernelLimits& k, const DeviceLimits& d) {
  std::size_t cap = std::min(k.work_group_size, d.max_work_group);
  if (d.cpu && k.private_bytes > 0) {
    cap =
        std::min<std::size_t>(cap, std::max<cl_ulong>(kCpuGroupPrivateBytes / k.private_bytes, 1));
  }
  return std::max<std::size_t>(cap, 1);
}

}  // namespace

std::size_t trace_local_size(const KernelLimits& k, const DeviceLimits& d) {
  constexpr std::size_t kTraceGroup = 64;
  const std::size_t cap = std::min({kTraceGroup, group_cap(k, d), d.max_items[0]});
  // Below 64, a multiple of the preferred size still fills whole SIMD lanes.
  if (cap >= k.preferred_multiple) return cap / k.preferred_multiple * k.preferred_multiple;
  return std::max<std::size_t>(cap, 1);
}

std::array<std::size_t, 2> render_local_size(std::size_t block_x, std::size_t block_y,
                                             const KernelLimits& k, const DeviceLimits& d) {
  std::size_t x = std::max<std::size_t>(block_x, 1), y = std::max<std::size_t>(block_y, 1);
  const std::size_t cap = group_cap(k, d);
  while (x * y > cap || x > d.max_items[0] || y > d.max_items[1]) {
    if (x >= y) {
      x = std::max<std::size_t>(x / 2, 1);
    } else {
      y = std::max<std::size_t>(y / 2, 1);
    }
    if (x == 1 && y == 1) break;
  }
  return {x, y};
}

std::size_t round_up(std::size_t n, std::size_t m) { return (n + m - 1) / m * m; }

}  // namespace octrace::opencl_detail
