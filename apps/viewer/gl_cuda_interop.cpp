// CUDA-OpenGL interop for the viewer's pixel buffer object (gl_cuda_interop.h): the CUDA runtime's
// graphics calls on the window's thread. The CUDA backend (backends/cuda) renders into the mapped
// pointer on its own thread, and checks that the pointer is memory of its device.
#include "gl_cuda_interop.h"

#include <GL/gl.h>
#include <cuda_gl_interop.h>
#include <cuda_runtime.h>
#include <fmt/format.h>

#include "octrace/error.h"

namespace octrace::view {

namespace {

std::string cuda_error(cudaError_t e) {
  return fmt::format("{}: {}", cudaGetErrorName(e), cudaGetErrorString(e));
}

cudaGraphicsResource_t as_resource(void* r) { return static_cast<cudaGraphicsResource_t>(r); }

}  // namespace

CudaGlBuffer::~CudaGlBuffer() {
  unmap();
  detach();
}

std::string CudaGlBuffer::attach(unsigned pbo) {
  detach();
  int count = 0;
  cudaError_t e = cudaGetDeviceCount(&count);
  if (e != cudaSuccess || count == 0) {
    cudaGetLastError();
    return e != cudaSuccess ? "no CUDA device (" + cuda_error(e) + ")" : "no CUDA device";
  }
  // The CUDA devices behind the current OpenGL context: none when OpenGL runs elsewhere.
  unsigned int gl_count = 0;
  int gl_devices[8] = {};
  e = cudaGLGetDevices(&gl_count, gl_devices, 8, cudaGLDeviceListAll);
  if (e != cudaSuccess || gl_count == 0) {
    cudaGetLastError();
    const char* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    return fmt::format("the OpenGL context ({}) is not on a CUDA device{}",
                       renderer ? renderer : "unknown renderer",
                       e != cudaSuccess ? " (" + cuda_error(e) + ")" : "");
  }
  e = cudaSetDevice(gl_devices[0]);
  if (e == cudaSuccess) {
    cudaGraphicsResource_t r = nullptr;
    e = cudaGraphicsGLRegisterBuffer(&r, pbo, cudaGraphicsRegisterFlagsWriteDiscard);
    if (e == cudaSuccess) {
      resource_ = r;
      return "";
    }
  }
  cudaGetLastError();
  return "cudaGraphicsGLRegisterBuffer failed (" + cuda_error(e) + ")";
}

void CudaGlBuffer::detach() {
  unmap();
  if (resource_) cudaGraphicsUnregisterResource(as_resource(resource_));
  resource_ = nullptr;
}

void* CudaGlBuffer::map(std::size_t& bytes) {
  if (!resource_) throw Error("view: the pixel buffer is not registered with CUDA");
  cudaGraphicsResource_t r = as_resource(resource_);
  cudaError_t e = cudaGraphicsMapResources(1, &r, nullptr);
  if (e != cudaSuccess)
    throw Error("view: cudaGraphicsMapResources failed (" + cuda_error(e) + ")");
  mapped_ = true;
  void* ptr = nullptr;
  e = cudaGraphicsResourceGetMappedPointer(&ptr, &bytes, r);
  if (e != cudaSuccess) {
    unmap();
    throw Error("view: cudaGraphicsResourceGetMappedPointer failed (" + cuda_error(e) + ")");
  }
  return ptr;
}

void CudaGlBuffer::unmap() {
  if (!mapped_) return;
  cudaGraphicsResource_t r = as_resource(resource_);
  cudaGraphicsUnmapResources(1, &r, nullptr);
  mapped_ = false;
}

}  // namespace octrace::view
