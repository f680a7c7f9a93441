#include "cuda_api.h"

#include <cuda_runtime_api.h>
#include <fmt/format.h>

#include <utility>

#include "common/test_fault.h"
#include "octrace/error.h"

namespace octrace::cuda_detail {

std::string error_string(int code) {
  const auto e = static_cast<cudaError_t>(code);
  return fmt::format("{}: {}", cudaGetErrorName(e), cudaGetErrorString(e));
}

void check(int code, const char* call) {
  if (code != cudaSuccess)
    throw Error(fmt::format("cuda: {} failed: {}", call, error_string(code)));
}

DeviceCount device_count() {
  DeviceCount r;
  const cudaError_t e = cudaGetDeviceCount(&r.count);
  r.error = static_cast<int>(e);
  if (e != cudaSuccess) {
    r.count = 0;
    r.reason = error_string(e);
    // A failed runtime initialisation is sticky per call but must not leak into later calls.
    (void)cudaGetLastError();
  } else if (r.count <= 0) {
    r.count = 0;
    r.reason = "cudaGetDeviceCount reported 0 devices";
  }
  return r;
}

DeviceProps device_props(int index) {
  cudaDeviceProp p{};
  check(cudaGetDeviceProperties(&p, index), "cudaGetDeviceProperties");
  DeviceProps d;
  d.index = index;
  d.name = p.name;
  d.sm_count = p.multiProcessorCount;
  d.total_memory = p.totalGlobalMem;
  d.major = p.major;
  d.minor = p.minor;
  d.max_threads_per_block = p.maxThreadsPerBlock;
  d.max_block_dim_x = p.maxThreadsDim[0];
  d.max_block_dim_y = p.maxThreadsDim[1];
  check(cudaDriverGetVersion(&d.driver_version), "cudaDriverGetVersion");
  check(cudaRuntimeGetVersion(&d.runtime_version), "cudaRuntimeGetVersion");
  return d;
}

std::string describe(const DeviceProps& p) {
  return fmt::format("{} (device {}, compute capability {}.{}, {} SMs, {:.1f} GiB)", p.name,
                     p.index, p.major, p.minor, p.sm_count,
                     static_cast<double>(p.total_memory) / (1024.0 * 1024.0 * 1024.0));
}

void set_device(int index) { check(cudaSetDevice(index), "cudaSetDevice"); }

int pointer_device(const void* ptr) {
  cudaPointerAttributes a{};
  if (ptr == nullptr || cudaPointerGetAttributes(&a, ptr) != cudaSuccess) {
    cudaGetLastError();  // the failed query must not stick to the next checked call
    return -1;
  }
  return a.type == cudaMemoryTypeDevice || a.type == cudaMemoryTypeManaged ? a.device : -1;
}

void synchronize(const char* what) {
  const cudaError_t e = cudaDeviceSynchronize();
  if (e != cudaSuccess)
    throw Error(
        fmt::format("cuda: cudaDeviceSynchronize after {} failed: {}", what, error_string(e)));
}

DeviceBuffer::DeviceBuffer(DeviceBuffer&& o) noexcept
    : ptr_(std::exchange(o.ptr_, nullptr)), bytes_(std::exchange(o.bytes_, 0)) {}

DeviceBuffer& DeviceBuffer::operator=(DeviceBuffer&& o) noexcept {
  if (this != &o) {
    release();
    ptr_ = std::exchange(o.ptr_, nullptr);
    bytes_ = std::exchange(o.bytes_, 0);
  }
  return *this;
}

DeviceBuffer::~DeviceBuffer() { release(); }

void DeviceBuffer::release() noexcept {
  // Errors cannot be reported from a destructor; a failing cudaFree means the context is already
  // lost, which the next checked call reports.
  if (ptr_ != nullptr) (void)cudaFree(ptr_);
  ptr_ = nullptr;
  bytes_ = 0;
}

void DeviceBuffer::reserve(std::size_t bytes, const char* what) {
  if (bytes == 0) bytes = 1;
  if (ptr_ != nullptr && bytes_ >= bytes) return;
  release();
  void* p = nullptr;
  // The test hook cuda-alloc answers as a device without the memory would, without the call.
  const cudaError_t e =
      test_fault(TestFault::CudaAlloc) ? cudaErrorMemoryAllocation : cudaMalloc(&p, bytes);
  if (e != cudaSuccess)
    throw Error(fmt::format("cuda: cudaMalloc of {} bytes for {} failed: {}", bytes, what,
                            error_string(e)));
  ptr_ = p;
  bytes_ = bytes;
}

void DeviceBuffer::upload(const void* src, std::size_t bytes, const char* what) {
  if (bytes == 0) return;
  if (bytes > bytes_)
    throw Error(fmt::format("cuda: internal error: {} bytes into the {}-byte {} buffer", bytes,
                            bytes_, what));
  const cudaError_t e = cudaMemcpy(ptr_, src, bytes, cudaMemcpyHostToDevice);
  if (e != cudaSuccess)
    throw Error(
        fmt::format("cuda: cudaMemcpy of {} bytes to {} failed: {}", bytes, what, error_string(e)));
}

void DeviceBuffer::download(void* dst, std::size_t bytes, const char* what) const {
  if (bytes == 0) return;
  if (bytes > bytes_)
    throw Error(fmt::format("cuda: internal error: {} bytes from the {}-byte {} buffer", bytes,
                            bytes_, what));
  const cudaError_t e = cudaMemcpy(dst, ptr_, bytes, cudaMemcpyDeviceToHost);
  if (e != cudaSuccess)
    throw Error(fmt::format("cuda: cudaMemcpy of {} bytes from {} failed: {}", bytes, what,
                            error_string(e)));
}

EventTimer::EventTimer() {
  cudaEvent_t a = nullptr, b = nullptr;
  check(cudaEventCreate(&a), "cudaEventCreate");
  const cudaError_t e = cudaEventCreate(&b);
  if (e != cudaSuccess) {
    (void)cudaEventDestroy(a);
    check(e, "cudaEventCreate");
  }
  start_ = a;
  stop_ = b;
}

EventTimer::~EventTimer() {
  if (start_ != nullptr) (void)cudaEventDestroy(static_cast<cudaEvent_t>(start_));
  if (stop_ != nullptr) (void)cudaEventDestroy(static_cast<cudaEvent_t>(stop_));
}

void EventTimer::start() {
  check(cudaEventRecord(static_cast<cudaEvent_t>(start_), 0), "cudaEventRecord");
}

void EventTimer::stop() {
  check(cudaEventRecord(static_cast<cudaEvent_t>(stop_), 0), "cudaEventRecord");
}

double EventTimer::elapsed_ms(const char* what) {
  // A device lost or reset while the kernel runs reports it here; the test hook cuda-lost returns
  // what such a device returns after the kernel has really run.
  cudaError_t e = cudaEventSynchronize(static_cast<cudaEvent_t>(stop_));
  if (test_fault(TestFault::CudaLost)) e = cudaErrorDevicesUnavailable;
  if (e != cudaSuccess)
    throw Error(fmt::format("cuda: {} failed while running: {}", what, error_string(e)));
  float ms = 0.0f;
  check(
      cudaEventElapsedTime(&ms, static_cast<cudaEvent_t>(start_), static_cast<cudaEvent_t>(stop_)),
      "cudaEventElapsedTime");
  return static_cast<double>(ms);
}

}  // namespace octrace::cuda_detail
