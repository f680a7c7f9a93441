#include "opencl_devices.h"

#include <fmt/format.h>

#include <regex>

#include "common/device_choice.h"
#include "octrace/error.h"

namespace octrace::opencl_detail {

namespace {

// A string property through a clGet*Info call: ask the size, then the bytes; drop the trailing
// NULs. `call` names the query in errors, e.g. "clGetDeviceInfo(CL_DEVICE_NAME)".
template <class Object, class Info, class Query>
std::string info_string(Query query, Object obj, Info what, const std::string& call) {
  std::size_t size = 0;
  check(query(obj, what, 0, nullptr, &size), call);
  std::string s(size, '\0');
  check(query(obj, what, size, s.data(), nullptr), call);
  while (!s.empty() && s.back() == '\0') s.pop_back();
  return s;
}

}  // namespace

std::string platform_string(cl_platform_id p, cl_platform_info what, const char* name) {
  return info_string(clGetPlatformInfo, p, what, fmt::format("clGetPlatformInfo({})", name));
}

std::string device_string(cl_device_id d, cl_device_info what, const char* name) {
  return info_string(clGetDeviceInfo, d, what, fmt::format("clGetDeviceInfo({})", name));
}

std::vector<cl_platform_id> platforms() {
  cl_uint count = 0;
  cl_int status = clGetPlatformIDs(0, nullptr, &count);
  if (status == kPlatformNotFoundKhr || (status == CL_SUCCESS && count == 0)) {
    throw BackendUnavailable("OpenCL: no platform installed");
  }
  check(status, "clGetPlatformIDs");
  std::vector<cl_platform_id> ids(count);
  check(clGetPlatformIDs(count, ids.data(), nullptr), "clGetPlatformIDs");
  return ids;
}

std::vector<cl_device_id> platform_devices(cl_platform_id p) {
  cl_uint count = 0;
  cl_int status = clGetDeviceIDs(p, CL_DEVICE_TYPE_ALL, 0, nullptr, &count);
  if (status == CL_DEVICE_NOT_FOUND || (status == CL_SUCCESS && count == 0)) return {};
  check(status, "clGetDeviceIDs");
  std::vector<cl_device_id> ids(count);
  check(clGetDeviceIDs(p, CL_DEVICE_TYPE_ALL, count, ids.data(), nullptr), "clGetDeviceIDs");
  return ids;
}

std::vector<DeviceEntry> enumerate_devices() {
  std::vector<DeviceEntry> out;
  for (cl_platform_id p : platforms()) {
    std::string pname = platform_string(p, CL_PLATFORM_NAME, "CL_PLATFORM_NAME");
    for (cl_device_id d : platform_devices(p)) {
      DeviceEntry e;
      e.platform = p;
      e.device = d;
      e.platform_name = pname;
      e.device_name = device_string(d, CL_DEVICE_NAME, "CL_DEVICE_NAME");
      e.type = device_value<cl_device_type>(d, CL_DEVICE_TYPE, "CL_DEVICE_TYPE");
      e.index = out.size();
      out.push_back(e);
    }
  }
  return out;
}

namespace {

std::string gib(cl_ulong bytes) { return fmt::format("{:.1f} GiB", bytes / 1073741824.0); }

}  // namespace

DeviceEntry select_device(const BackendOptions& opts) {
  std::vector<DeviceEntry> devices = enumerate_devices();
  if (devices.empty()) throw BackendUnavailable("OpenCL: the installed platforms have no device");
  std::vector<std::string> labels;
  for (const DeviceEntry& e : devices) labels.push_back(e.label());
  if (const auto chosen = choose_device(opts.device, labels, "OpenCL", "\"platform / device\"")) {
    return devices[*chosen];
  }
  for (const DeviceEntry& e : devices) {
    if (e.type & CL_DEVICE_TYPE_GPU) return e;
  }
  return devices.front();
}

int opencl_c_version(const std::string& s) {
  static const std::regex re(R"(OpenCL C (\d+)\.(\d+))");
  std::smatch m;
  if (!std::regex_search(s, m, re)) return 0;
  return std::stoi(m[1]) * 100 + std::stoi(m[2]);
}

bool device_has_fp64(cl_device_id d) {
  std::string ext = device_string(d, CL_DEVICE_EXTENSIONS, "CL_DEVICE_EXTENSIONS");
  if (ext.find("cl_khr_fp64") != std::string::npos) return true;
  cl_device_fp_config cfg = 0;
  // CL_DEVICE_DOUBLE_FP_CONFIG is core from 1.2; older drivers answer CL_INVALID_VALUE.
  if (clGetDeviceInfo(d, CL_DEVICE_DOUBLE_FP_CONFIG, sizeof(cfg), &cfg, nullptr) != CL_SUCCESS) {
    return false;
  }
  return cfg != 0;
}

std::string type_name(cl_device_type t) {
  if (t & CL_DEVICE_TYPE_GPU) return "GPU";
  if (t & CL_DEVICE_TYPE_CPU) return "CPU";
  if (t & CL_DEVICE_TYPE_ACCELERATOR) return "accelerator";
  return "other";
}

std::vector<std::string> device_info_lines() {
  std::vector<std::string> lines;
  std::size_t index = 0;
  std::vector<cl_platform_id> ps = platforms();
  for (std::size_t pi = 0; pi < ps.size(); ++pi) {
    cl_platform_id p = ps[pi];
    lines.push_back(fmt::format("OpenCL platform {}: {} ({})", pi,
                                platform_string(p, CL_PLATFORM_NAME, "CL_PLATFORM_NAME"),
                                platform_string(p, CL_PLATFORM_VERSION, "CL_PLATFORM_VERSION")));
    std::vector<cl_device_id> ds = platform_devices(p);
    if (ds.empty()) lines.push_back("  no devices");
    for (cl_device_id d : ds) {
      lines.push_back(fmt::format(
          "  device {}: {} [{}], {} compute units, {} global memory, {} max allocation, fp64 {}, "
          "{}",
          index++, device_string(d, CL_DEVICE_NAME, "CL_DEVICE_NAME"),
          type_name(device_value<cl_device_type>(d, CL_DEVICE_TYPE, "CL_DEVICE_TYPE")),
          device_value<cl_uint>(d, CL_DEVICE_MAX_COMPUTE_UNITS, "CL_DEVICE_MAX_COMPUTE_UNITS"),
          gib(device_value<cl_ulong>(d, CL_DEVICE_GLOBAL_MEM_SIZE, "CL_DEVICE_GLOBAL_MEM_SIZE")),
          gib(device_value<cl_ulong>(d, CL_DEVICE_MAX_MEM_ALLOC_SIZE,
                                     "CL_DEVICE_MAX_MEM_ALLOC_SIZE")),
          device_has_fp64(d) ? "yes" : "no",
          device_string(d, CL_DEVICE_OPENCL_C_VERSION, "CL_DEVICE_OPENCL_C_VERSION")));
    }
  }
  return lines;
}

}  // namespace octrace::opencl_detail
