// OpenCL platforms and devices: enumeration in the order --device numbers them, the choice that
// --device makes, the info queries the backend needs, and the device lines of `octrace info`.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "octrace/registry.h"
#include "opencl_errors.h"

namespace octrace::opencl_detail {

std::string platform_string(cl_platform_id p, cl_platform_info what, const char* name);
std::string device_string(cl_device_id d, cl_device_info what, const char* name);

template <class T>
T device_value(cl_device_id d, cl_device_info what, const char* name) {
  T v{};
  check(clGetDeviceInfo(d, what, sizeof(T), &v, nullptr),
        std::string("clGetDeviceInfo(") + name + ")");
  return v;
}

struct DeviceEntry {
  cl_platform_id platform = nullptr;
  cl_device_id device = nullptr;
  std::string platform_name;
  std::string device_name;
  cl_device_type type = 0;
  std::size_t index = 0;  // global index across platforms, as --device takes it
  std::string label() const { return platform_name + " / " + device_name; }
};

// The installed platforms; throws BackendUnavailable when there is none.
std::vector<cl_platform_id> platforms();
// The devices of one platform, empty when it has none.
std::vector<cl_device_id> platform_devices(cl_platform_id p);
// Every device of every platform, in platform order: the numbering of --device and `octrace info`.
std::vector<DeviceEntry> enumerate_devices();

// The device opts.device names (see make_opencl_backend); throws BackendUnavailable when there is
// no device at all, OptionError("--device") when opts.device names none.
DeviceEntry select_device(const BackendOptions& opts);

// "OpenCL C 1.2 PoCL" -> 102; 0 when the string names no version.
int opencl_c_version(const std::string& s);
bool device_has_fp64(cl_device_id d);
// "GPU", "CPU", "accelerator" or "other".
std::string type_name(cl_device_type t);

// One line per platform and per device, as opencl_info_lines() documents; throws on a failed query.
std::vector<std::string> device_info_lines();

}  // namespace octrace::opencl_detail
