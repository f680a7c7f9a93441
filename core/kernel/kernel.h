/* The whole shared kernel. A backend's entry file includes its compat.h and globals.h, then this
 * file; every header below includes what it needs by path from core/, so the order here does not
 * matter and any header may also be included alone (tests/kernel_headers checks each one).
 * Nothing here tests which compiler is reading it. Map of the tree: docs/architecture.md. */
#ifndef OCT_KERNEL_KERNEL_H
#define OCT_KERNEL_KERNEL_H

#include "kernel/entry/entry.h"
#include "kernel/entry/probe.h"

#endif
