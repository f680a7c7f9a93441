/* What every kernel function reads: the buffers of OCT_ALL_BUFFERS as global pointers, and the
 * scene info. Each backend's globals.h defines oct_fetch(kg, buffer, index) over this struct. */
#ifndef OCT_KERNEL_BASE_KERNEL_GLOBALS_H
#define OCT_KERNEL_BASE_KERNEL_GLOBALS_H

#include "kernel/base/buffer_list.h"
#include "kernel/base/shared_types.h"

typedef struct OctKernelGlobals {
#define OCT_X_GLOBAL_MEMBER(type, name) oct_global const type* name;
  OCT_ALL_BUFFERS(OCT_X_GLOBAL_MEMBER)
#undef OCT_X_GLOBAL_MEMBER
  OctSceneInfo info;
} OctKernelGlobals;

#endif
