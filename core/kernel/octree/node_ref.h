/* The layout-neutral view of one octree node that every traversal works with. Each layout's
 * accessors (octree/<layout>/access.h) fill it from their own records, so a traversal never sees a
 * record and never asks which layout it is in; octree/layout.h is the one place that dispatches.
 * Private to the kernel (registers only), so it is not bound by the shared-struct rules. */
#ifndef OCT_KERNEL_OCTREE_NODE_REF_H
#define OCT_KERNEL_OCTREE_NODE_REF_H

#include "kernel/base/shared_types.h"

typedef struct OctNodeRef {
  float4 box;     /* the node's cube: centre xyz, half-size w */
  int32_t handle; /* the layout's name for the node (an index into its buffer); queues store it */
  int32_t kind;   /* OCT_NODE_* */
  int32_t leaf;   /* the layout's name for the leaf's primitive list (matrix column), or -1 */
  uint32_t key;   /* layout-private word: the Morton key in the hash layout, else unused */
} OctNodeRef;

#endif
