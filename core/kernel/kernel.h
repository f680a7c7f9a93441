/* The whole shared kernel, in dependency order. A backend includes its compat.h and globals.h,
 * then this file. Nothing here tests which compiler is reading it. */
#ifndef OCT_KERNEL_KERNEL_H
#define OCT_KERNEL_KERNEL_H

#include "types.h"
#include "features.h"
#include "buffers.h"
#include "kernel_globals.h"
#include "math.h"
#include "ray.h"
#include "intersect_box.h"
#include "intersect_triangle.h"
#include "intersect_sphere.h"
#include "primitives.h"
#include "layout_linear.h"
#include "layout_hash.h"
#include "layout.h"
#include "traverse_exhaustive.h"
#include "traverse_bfs.h"
#include "trace.h"
#include "camera.h"
#include "shade.h"
#include "entry.h"
#include "probe.h"

#endif
