/* The one list of device buffers. It drives the kernel globals struct, host uploads, CUDA
 * parameters and OpenCL kernel arguments: X(type, name). The per-frame lights buffer is last. */
#ifndef OCT_KERNEL_BUFFERS_H
#define OCT_KERNEL_BUFFERS_H

#define OCT_SCENE_BUFFERS(X) \
  X(float4, vertices)        \
  X(float4, spheres)         \
  X(OctPrim, prims)          \
  X(OctMaterial, materials)  \
  X(OctNode, nodes)          \
  X(int32_t, leaf_prims)

#define OCT_FRAME_BUFFERS(X) X(OctLight, lights)

#define OCT_ALL_BUFFERS(X) OCT_SCENE_BUFFERS(X) OCT_FRAME_BUFFERS(X)

#endif
