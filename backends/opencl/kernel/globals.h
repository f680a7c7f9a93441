/* How OpenCL kernel code reads the device buffers: every buffer is a __global pointer member of
 * OctKernelGlobals (core/kernel/base/kernel_globals.h), filled from the kernel arguments by
 * entry.cl. */
#ifndef OCT_OPENCL_GLOBALS_H
#define OCT_OPENCL_GLOBALS_H

#define oct_fetch(kg, buffer, index) ((kg)->buffer[(index)])

#endif
