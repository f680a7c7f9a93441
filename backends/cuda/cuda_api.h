// The CUDA runtime as the host backend uses it: checked calls that throw octrace::Error naming the
// call and cudaGetErrorString, and small owners for device memory and events. Only cuda_api.cpp
// includes the CUDA headers (their float4 would collide with the host's, see launch.h).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace octrace::cuda_detail {

// "cudaErrorNoDevice: no CUDA-capable device is detected" for a cudaError_t value.
std::string error_string(int code);
// Throws Error("cuda: <call> failed: <error_string>") unless code is cudaSuccess.
void check(int code, const char* call);

// cudaGetDeviceCount without throwing: count > 0, or count 0 with the reason (the error string
// when the call failed, e.g. no driver, or a sentence when it returned zero devices).
struct DeviceCount {
  int count = 0;
  int error = 0;  // the cudaError_t of cudaGetDeviceCount
  std::string reason;
};
DeviceCount device_count();

struct DeviceProps {
  int index = 0;
  std::string name;
  int sm_count = 0;
  std::uint64_t total_memory = 0;
  int major = 0, minor = 0;
  int max_threads_per_block = 0;
  int max_block_dim_x = 0, max_block_dim_y = 0;
  int driver_version = 0, runtime_version = 0;  // e.g. 13000
};
DeviceProps device_props(int index);
// "NVIDIA H100 80GB HBM3 (device 0, compute capability 9.0, 132 SMs, 79.2 GiB)"
std::string describe(const DeviceProps& p);

void set_device(int index);
// The device whose memory `ptr` points into (cudaPointerGetAttributes), or -1 for host memory, an
// unknown pointer or a failed query.
int pointer_device(const void* ptr);
void synchronize(const char* what);  // cudaDeviceSynchronize, checked, naming what it waited for

// Owns one cudaMalloc allocation. Reallocating discards the contents.
class DeviceBuffer {
 public:
  DeviceBuffer() = default;
  DeviceBuffer(const DeviceBuffer&) = delete;
  DeviceBuffer& operator=(const DeviceBuffer&) = delete;
  DeviceBuffer(DeviceBuffer&& o) noexcept;
  DeviceBuffer& operator=(DeviceBuffer&& o) noexcept;
  ~DeviceBuffer();

  // Makes room for at least `bytes` (at least 1); `what` names the buffer in errors.
  void reserve(std::size_t bytes, const char* what);
  void upload(const void* src, std::size_t bytes, const char* what);    // host to device
  void download(void* dst, std::size_t bytes, const char* what) const;  // device to host
  void* get() const { return ptr_; }
  std::size_t capacity() const { return bytes_; }

 private:
  void release() noexcept;
  void* ptr_ = nullptr;
  std::size_t bytes_ = 0;
};

// A pair of CUDA events around GPU work, for kernel times.
class EventTimer {
 public:
  EventTimer();
  EventTimer(const EventTimer&) = delete;
  EventTimer& operator=(const EventTimer&) = delete;
  ~EventTimer();
  void start();
  void stop();
  // Waits for the stop event (so errors of the timed kernel surface here) and returns the time.
  double elapsed_ms(const char* what);

 private:
  void* start_ = nullptr;
  void* stop_ = nullptr;
};

}  // namespace octrace::cuda_detail
