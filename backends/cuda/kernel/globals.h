/* Buffer access for the CUDA backend (DESIGN.md section 3): every read of a scene buffer goes
 * through oct_fetch, one macro over one overloaded load.
 *
 * The scene buffers are read-only for the whole launch, so loads of the types __ldg has overloads
 * for (float4 vertices and spheres, int32_t leaf lists) take the read-only data path explicitly.
 * __ldg has no overloads for the shared structs (OctPrim, OctLinearNode, OctHashNode, OctMaterial,
 * OctLight); those are plain loads. On sm_80 and sm_90 global loads are cached in the unified L1
 * either way, so the difference is small; the explicit form documents that the data never changes
 * during a launch. Read by nvcc only, after compat.h and before core/kernel/kernel.h. */
#ifndef OCT_CUDA_KERNEL_GLOBALS_H
#define OCT_CUDA_KERNEL_GLOBALS_H

template <class T>
static __device__ __forceinline__ T oct_cuda_load(const T* p) {
  return *p;
}
static __device__ __forceinline__ float4 oct_cuda_load(const float4* p) { return __ldg(p); }
static __device__ __forceinline__ int32_t oct_cuda_load(const int32_t* p) { return __ldg(p); }

#define oct_fetch(kg, buffer, index) oct_cuda_load(&(kg)->buffer[(index)])

#endif
