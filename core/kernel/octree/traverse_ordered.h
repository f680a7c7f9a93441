/* Ordered traversal: depth first, children front to back along the ray, ending as soon as the
 * closest hit lies before the next cell's entry (after Revelles et al. 2000 and Laine and Karras
 * 2010, here with a short stack instead of their parametric or restart schemes).
 *
 * Order. A ray crosses the eight children of a node in an order where each step flips octant bits
 * from the ray's entry side to its exit side, so visiting octant i ^ flip for i = 0..7, with flip
 * the sign bits of the direction (bit set for a negative component), is front to back for every
 * child the ray meets. The sign is read from the reciprocal (1/-0 = -inf), so a -0 component is
 * treated as negative and a +0 as positive; a zero component never moves the ray along that
 * axis, so either order is right for it.
 *
 * Early exit. A child is skipped when its entry distance lies beyond the closest hit so far. A hit
 * closer than that lies in some cell the ray crosses at that distance, which is visited earlier
 * (its entry is nearer) and lists the primitive (the builder's conservative lists); the cut is
 * widened by 1 + 2 gamma3 so that the rounding of the entry distance cannot drop a cell whose
 * true entry equals the hit distance, which keeps the lower-id rule on ties (geom/hit.h).
 *
 * Stack. Children that pass the box test are pushed far to near, so the nearest is on top. At
 * most eight are pushed per internal node and one of them is popped before the next push, so a
 * tree of depth d holds at most 7 (d - 1) + 8 entries: OCT_ORDERED_STACK_SIZE covers the deepest
 * tree any layout allows (OCT_MORTON_MAX_DEPTH). An entry keeps the whole node reference, because
 * the sparse layout cannot rebuild a node's cube from its handle. Should the bound ever be
 * exceeded, the ray is flagged (OCT_PIXEL_QUEUE_OVERFLOW) rather than silently truncated.
 *
 * With any_hit (an occlusion query) the walk ends at the first primitive hit in the ray's range. */
#ifndef OCT_KERNEL_OCTREE_TRAVERSE_ORDERED_H
#define OCT_KERNEL_OCTREE_TRAVERSE_ORDERED_H

#include "kernel/base/kernel_globals.h"
#include "kernel/base/vec3.h"
#include "kernel/geom/box.h"
#include "kernel/geom/hit.h"
#include "kernel/geom/ray.h"
#include "kernel/octree/layout.h"
#include "kernel/octree/leaf_test.h"
#include "kernel/octree/node_ref.h"

#define OCT_ORDERED_STACK_SIZE (7 * OCT_MORTON_MAX_DEPTH + 1)

/* The octant order mask for the ray: bit a set when the direction's component a is negative
 * (including -0). */
oct_device_inline uint32_t ordered_flip(oct_private const OctRayState* ray) {
  return (ray->inv_dir.x < 0.0f ? 1u : 0u) | (ray->inv_dir.y < 0.0f ? 2u : 0u) |
         (ray->inv_dir.z < 0.0f ? 4u : 0u);
}

/* 1 when a cell entered at t_enter may still hold a hit at or before the closest one so far. */
oct_device_inline int ordered_may_improve(float t_enter, oct_private const OctHitState* hit) {
  return t_enter <= hit->t * (1.0f + 2.0f * OCT_GAMMA3);
}

oct_device_inline void traverse_ordered(oct_private const OctKernelGlobals* kg,
                                        oct_private const OctRayState* ray,
                                        oct_private OctHitState* hit, int any_hit) {
  OctNodeRef stack[OCT_ORDERED_STACK_SIZE];
  float stack_enter[OCT_ORDERED_STACK_SIZE];
  int top = 0;
  OctNodeRef node;
  float te, tx;
  if (!layout_root(kg, &node)) return;
  hit->nodes_visited += 1u;
  if (!box_intersect(node.box, ray, &te, &tx)) return;
  uint32_t flip = ordered_flip(ray);
  for (;;) {
    if (node.kind == OCT_NODE_LEAF) {
      leaf_test(kg, ray, &node, hit, any_hit);
      if (any_hit && hit->prim >= 0) return;
    } else if (node.kind == OCT_NODE_INTERNAL) {
      /* Far to near, so that the nearest child ends on top. */
      for (int i = 7; i >= 0; --i) {
        uint32_t octant = (uint32_t)i ^ flip;
        OctNodeRef c;
        if (!layout_child(kg, &node, octant, &c)) continue;
        if (c.kind != OCT_NODE_LEAF && c.kind != OCT_NODE_INTERNAL) continue;
        hit->nodes_visited += 1u;
        if (!box_intersect(c.box, ray, &te, &tx)) continue;
        if (!ordered_may_improve(te, hit)) continue;
        if (top < OCT_ORDERED_STACK_SIZE) {
          stack[top] = c;
          stack_enter[top] = te;
          top += 1;
        } else {
          hit->flags |= OCT_PIXEL_QUEUE_OVERFLOW;
        }
      }
    }
    /* The next cell that can still hold a closer hit. */
    for (;;) {
      if (top == 0) return;
      top -= 1;
      if (ordered_may_improve(stack_enter[top], hit)) break;
    }
    node = stack[top];
  }
}

#endif
