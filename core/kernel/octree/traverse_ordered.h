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
#include "kernel/octree/cell_ray.h"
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

/* The distances along the ray to a node's three planes per axis (lower face, mid-plane, upper
 * face): the faces of its eight children, which lie exactly on them (the builder's dyadic grid,
 * core/src/octree_build.cpp), so testing a child with them gives the same bits as box_intersect
 * on the child's own cube, for a third of the arithmetic. Kept per axis and half as the slab's
 * near and far distance (box_slab_t's choice by the reciprocal's sign, the far one already
 * widened), so that each child's test is three max and three min steps. */
typedef struct OctNodePlanes {
  float tn[3][2]; /* [axis][half: 0 lower, 1 upper] near distance of the child's slab */
  float tf[3][2]; /* far distance, times far_scale */
} OctNodePlanes;

/* One axis of ordered_planes: the near and far distances of the lower and upper half's slab, from
 * the node's centre c and half-size h on that axis, the ray's origin o and reciprocal inv there,
 * neg = inv < 0 (which the packet walk takes from its shared signs), and far_scale. */
oct_device_inline void ordered_axis_planes(float c, float h, float o, float inv, int neg,
                                           float far_scale, oct_private float* tn0,
                                           oct_private float* tf0, oct_private float* tn1,
                                           oct_private float* tf1) {
  float lo = ((c - h) - o) * inv;
  float mid = (c - o) * inv;
  float hi = ((c + h) - o) * inv;
  *tn0 = neg ? mid : lo;
  *tf0 = (neg ? lo : mid) * far_scale;
  *tn1 = neg ? hi : mid;
  *tf1 = (neg ? mid : hi) * far_scale;
}

oct_device_inline OctNodePlanes ordered_planes(float4 box, oct_private const OctRayState* ray) {
  OctNodePlanes p;
  ordered_axis_planes(box.x, box.w, ray->org.x, ray->inv_dir.x, ray->inv_dir.x < 0.0f,
                      ray->far_scale, &p.tn[0][0], &p.tf[0][0], &p.tn[0][1], &p.tf[0][1]);
  ordered_axis_planes(box.y, box.w, ray->org.y, ray->inv_dir.y, ray->inv_dir.y < 0.0f,
                      ray->far_scale, &p.tn[1][0], &p.tf[1][0], &p.tn[1][1], &p.tf[1][1]);
  ordered_axis_planes(box.z, box.w, ray->org.z, ray->inv_dir.z, ray->inv_dir.z < 0.0f,
                      ray->far_scale, &p.tn[2][0], &p.tf[2][0], &p.tn[2][1], &p.tf[2][1]);
  return p;
}

/* The entry distance into a child whose slabs on x, y, z have near distances n0, n1, n2 and far
 * distances f0, f1, f2 (ordered_planes' halves), within (tmin, tmax): box_slab_t's updates in the
 * same order (a NaN distance keeps the previous bound), checked once at the end, which gives the
 * same answer because the updates only raise t0 and lower t1. 1 when the slabs overlap. */
oct_device_inline int ordered_slabs_enter(float tmin, float tmax, float n0, float f0, float n1,
                                          float f1, float n2, float f2,
                                          oct_private float* t_enter) {
  float t0 = tmin, t1 = tmax;
  t0 = n0 > t0 ? n0 : t0;
  t1 = f0 < t1 ? f0 : t1;
  t0 = n1 > t0 ? n1 : t0;
  t1 = f1 < t1 ? f1 : t1;
  t0 = n2 > t0 ? n2 : t0;
  t1 = f2 < t1 ? f2 : t1;
  *t_enter = t0;
  return t0 <= t1;
}

/* box_intersect of the child in `octant`, from its parent's planes (ordered_slabs_enter). */
oct_device_inline int ordered_child_hit(oct_private const OctNodePlanes* p,
                                        oct_private const OctRayState* ray, uint32_t octant,
                                        oct_private float* t_enter) {
  uint32_t bx = octant & 1u, by = (octant >> 1) & 1u, bz = (octant >> 2) & 1u;
  return ordered_slabs_enter(ray->tmin, ray->tmax, p->tn[0][bx], p->tf[0][bx], p->tn[1][by],
                             p->tf[1][by], p->tn[2][bz], p->tf[2][bz], t_enter);
}

/* One axis of a content box's slab for a ray with origin o and reciprocal inv there: near and far
 * distance as box_slab_t chooses them, the far one times far_scale. */
oct_device_inline void ordered_content_axis(float lo, float hi, float o, float inv, int neg,
                                            float far_scale, oct_private float* tn,
                                            oct_private float* tf) {
  float a = (lo - o) * inv;
  float b = (hi - o) * inv;
  *tn = neg ? b : a;
  *tf = (neg ? a : b) * far_scale;
}

/* For a child the ray enters at *t_enter: 1 when the ray also meets the child's content box
 * (layout_content_box) in its range, with *t_enter raised to the entry into that box, or 1 and
 * *t_enter unchanged where the layout stores no box. The box holds every point of the child's
 * primitives inside its cube with a margin of one 1/255 step (the builder checks it), so a hit
 * that the child could give at or before the cut lies in the box, and the later entry is a valid
 * early-exit distance (a hit in the child cannot come before it). */
oct_device_inline int ordered_content_enter(oct_private const OctKernelGlobals* kg,
                                            oct_private const OctNodeRef* child,
                                            oct_private const OctRayState* cell,
                                            oct_private float* t_enter) {
  float lo[3], hi[3], tn[3], tf[3];
  if (!layout_content_box(kg, child, lo, hi)) return 1;
  ordered_content_axis(lo[0], hi[0], cell->org.x, cell->inv_dir.x, cell->inv_dir.x < 0.0f,
                       cell->far_scale, &tn[0], &tf[0]);
  ordered_content_axis(lo[1], hi[1], cell->org.y, cell->inv_dir.y, cell->inv_dir.y < 0.0f,
                       cell->far_scale, &tn[1], &tf[1]);
  ordered_content_axis(lo[2], hi[2], cell->org.z, cell->inv_dir.z, cell->inv_dir.z < 0.0f,
                       cell->far_scale, &tn[2], &tf[2]);
  return ordered_slabs_enter(cell->tmin, cell->tmax, tn[0], tf[0], tn[1], tf[1], tn[2], tf[2],
                             t_enter);
}

/* The largest entry distance at which a cell may still hold a hit at or before one at t: the cut
 * of the early exit, widened so that rounding cannot drop a cell entered exactly at t. */
oct_device_inline float ordered_cut(float t) { return t * (1.0f + 2.0f * OCT_GAMMA3); }

/* 1 when a cell entered at t_enter may still hold a hit at or before the closest one so far. */
oct_device_inline int ordered_may_improve(float t_enter, oct_private const OctHitState* hit) {
  return t_enter <= ordered_cut(hit->t);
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
  /* Cubes are tested in the tree's frame (octree/cell_ray.h), primitives with the ray itself. */
  OctRayState cell = octree_cell_ray(kg, ray);
  hit->nodes_visited += 1u;
  if (!box_intersect(node.box, &cell, &te, &tx)) return;
  uint32_t flip = ordered_flip(ray);
  for (;;) {
    if (node.kind == OCT_NODE_LEAF) {
      leaf_test(kg, ray, &node, hit, any_hit);
      if (any_hit && hit->prim >= 0) return;
    } else if (node.kind == OCT_NODE_INTERNAL) {
      OctNodePlanes planes = ordered_planes(node.box, &cell);
      /* Octants the layout knows to be empty are skipped first (the sparse child mask), then
       * the box test, which needs only the parent's planes, so that a child the ray misses is
       * never fetched. Far to near, so that the nearest child ends on top. */
      uint32_t present = layout_child_mask(kg, &node);
      for (int i = 7; i >= 0; --i) {
        uint32_t octant = (uint32_t)i ^ flip;
        if (((present >> octant) & 1u) == 0u) continue;
        if (!ordered_child_hit(&planes, &cell, octant, &te)) continue;
        if (!ordered_may_improve(te, hit)) continue;
        OctNodeRef c;
        if (!layout_child(kg, &node, octant, &c)) continue;
        if (c.kind != OCT_NODE_LEAF && c.kind != OCT_NODE_INTERNAL) continue;
        if (!ordered_content_enter(kg, &c, &cell, &te) || !ordered_may_improve(te, hit)) continue;
        hit->nodes_visited += 1u;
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
