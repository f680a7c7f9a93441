/* The closest hit of one ray as a traversal builds it. */
#ifndef OCT_KERNEL_GEOM_HIT_H
#define OCT_KERNEL_GEOM_HIT_H

#include "kernel/base/shared_types.h"

/* The closest hit found so far. Equal t is broken towards the lower primitive id so that every
 * traversal order and every backend agree on ties. */
typedef struct OctHitState {
  int prim;
  float t;
  uint32_t nodes_visited; /* tree nodes fetched and considered (layout records read) */
  uint32_t prims_tested;  /* primitive tests */
  uint32_t flags;
} OctHitState;

oct_device_inline OctHitState hit_init(void) {
  OctHitState h;
  h.prim = -1;
  h.t = OCT_INFINITY;
  h.nodes_visited = 0u;
  h.prims_tested = 0u;
  h.flags = 0u;
  return h;
}

/* Keeps the candidate if it is closer, or equally close with a lower id. */
oct_device_inline void hit_offer(oct_private OctHitState* hit, int prim, float t) {
  int keep = (t < hit->t) | ((t == hit->t) & ((hit->prim < 0) | (prim < hit->prim)));
  hit->t = keep ? t : hit->t;
  hit->prim = keep ? prim : hit->prim;
}

#endif
