// CUDA-OpenGL interop for the viewer's pixel buffer object (docs/viewer.md): the buffer is
// registered with CUDA for write-discard, mapped each frame so the CUDA backend writes the frame's
// display pixels straight into it, and unmapped before OpenGL unpacks it into the texture. Built
// only with the CUDA backend (OCTRACE_HAVE_CUDA_GL_INTEROP, apps/viewer/CMakeLists.txt); every
// call must come from the thread whose OpenGL context is current. No CUDA or GL types cross this
// header, so view_window.cpp does not see CUDA's headers.
#pragma once

#include <cstddef>
#include <string>

namespace octrace::view {

class CudaGlBuffer {
 public:
  CudaGlBuffer() = default;
  CudaGlBuffer(const CudaGlBuffer&) = delete;
  CudaGlBuffer& operator=(const CudaGlBuffer&) = delete;
  ~CudaGlBuffer();  // unmaps and unregisters

  // Registers the OpenGL buffer object `pbo` (with its storage already specified) with CUDA.
  // Returns "" on success, else why not: no CUDA device, the OpenGL context is not on a CUDA
  // device (e.g. Mesa's software renderer under xvfb), or the registration's CUDA error.
  std::string attach(unsigned pbo);
  // Unregisters (before the buffer is re-specified or deleted, or when leaving the path).
  void detach();
  bool attached() const { return resource_ != nullptr; }

  // Maps the buffer into CUDA and returns its device pointer and size; throws Error naming the
  // CUDA call on failure. unmap() hands it back to OpenGL (a no-op when not mapped).
  void* map(std::size_t& bytes);
  void unmap();
  bool mapped() const { return mapped_; }

 private:
  void* resource_ = nullptr;  // cudaGraphicsResource_t
  bool mapped_ = false;
};

}  // namespace octrace::view
