/* Ordered traversal of a packet of rays: up to OCT_PACKET_LANES rays whose directions share their
 * signs walk the tree together, front to back in the order those signs give (the order
 * traverse_ordered.h derives, the same for every lane), so that the walk's work per node (the
 * node's planes, the child mask, the child fetch, the stack) is paid once per packet instead of
 * once per ray. Rays from one origin through neighbouring pixels enter nearly the same cells, which
 * is what a camera's primary rays are and what `trace` of a camera's rays gets (entry/entry.h).
 *
 * Each lane keeps its own closest hit. A child is pushed with the lanes whose own box test passes
 * and whose own cut (traverse_ordered.h's ordered_may_improve) admits its entry distance, and with
 * each lane's entry distance, so that a popped child is walked only for the lanes that can still
 * find a closer hit there; a leaf tests its primitives for exactly those lanes, each with its own
 * ray and the one-ray test's arithmetic (geom/primitive.h). Seen from one lane, then, the walk is
 * its one-ray walk: the nodes where it is among the walking lanes come in the same depth-first,
 * front-to-back order (the order is the packet's shared one, which is the lane's own), each with
 * the cut that lane's earlier leaves left, so it tests the same primitives, counts the same
 * nodes and ends with the same hit, bit for bit; the nodes it is carried through for the other
 * lanes cost it nothing. tests/test_backend_packets.cpp holds the TBB and OpenCL backends to that.
 *
 * Stack: as traverse_ordered.h, one entry per pushed child, at most 7 (d - 1) + 8.
 *
 * The lane loops are written so that both GCC (TBB) and LLVM (PoCL) make vector code of them:
 * the loop over lanes is the innermost one, with no loop inside it, and it stores only into local
 * arrays (copied out after the loop where the caller wants them). LLVM vectorizes innermost loops
 * only, and an eight-trip loop that stores through a parameter needs run-time alias checks, which
 * it does not pay for so short a loop; such loops ran one lane at a time on PoCL
 * (docs/decisions.md, OpenCL packets). */
#ifndef OCT_KERNEL_OCTREE_TRAVERSE_PACKET_H
#define OCT_KERNEL_OCTREE_TRAVERSE_PACKET_H

#include "kernel/base/kernel_globals.h"
#include "kernel/base/lanes8.h"
#include "kernel/base/vec3.h"
#include "kernel/geom/box.h"
#include "kernel/geom/hit.h"
#include "kernel/geom/primitive.h"
#include "kernel/geom/ray.h"
#include "kernel/octree/cell_ray.h"
#include "kernel/octree/layout.h"
#include "kernel/octree/node_ref.h"
#include "kernel/octree/sparse/corners.h"
#include "kernel/octree/traverse_ordered.h"

/* Rays per packet: one AVX2 register of floats, and a row segment of a camera's rays. */
#define OCT_PACKET_LANES OCT_LANES8

/* A packet's input: up to OCT_PACKET_LANES rays as the caller has them (world frame, one array per
 * component), lanes count .. OCT_PACKET_LANES - 1 unused. The entries fill it (entry/entry.h). */
typedef struct OctPacketRays {
  float org[3][OCT_PACKET_LANES];
  float dir[3][OCT_PACKET_LANES];
  float tmin[OCT_PACKET_LANES];
  float tmax[OCT_PACKET_LANES];
  uint32_t count;
} OctPacketRays;

/* The packet's rays, set up (trace_ray_setup) once for every lane, one array per component so that
 * the per-lane loops below are plain loops over arrays: in the tree's frame (octree/cell_ray.h)
 * for the cells, in the world frame for the primitives. */
typedef struct OctPacket {
  float org[3][OCT_PACKET_LANES]; /* the cell ray's origin (octree_cell_ray) */
  float inv[3][OCT_PACKET_LANES];
  float tmin[OCT_PACKET_LANES];
  float tmax[OCT_PACKET_LANES];
  float far_scale[OCT_PACKET_LANES];
  /* For the triangle test (geom/triangle.h): each lane's axes (kx, ky, kz) and shear, and when
   * every live lane has the same axes (same_axes), k and the world-frame origin permuted to them.
   */
  int lane_k[3][OCT_PACKET_LANES];
  float shear[3][OCT_PACKET_LANES];
  float sorg[3][OCT_PACKET_LANES];
  /* For the sphere test and packet_lane_ray: the world-frame origin and the direction. */
  float worg[3][OCT_PACKET_LANES];
  float wdir[3][OCT_PACKET_LANES];
  int k[3];
  uint32_t same_axes;
  uint32_t together; /* 1: every live lane's direction has the same signs, so they walk as one */
  uint32_t flip;     /* ordered_flip, the same for every live lane when together */
  uint32_t live;     /* bit l set: lane l holds a ray that ray_is_valid accepts */
} OctPacket;

/* ordered_planes for every lane. */
typedef struct OctPacketPlanes {
  float tn[3][2][OCT_PACKET_LANES];
  float tf[3][2][OCT_PACKET_LANES];
} OctPacketPlanes;

/* The packet of `in`: each lane's ray_is_valid and trace_ray_setup (the same functions, so the
 * same values as a one-ray trace's), written straight into the packet's arrays by one loop over
 * the lanes. A lane that holds no valid ray gets a ray that no box test passes (tmin > tmax) and
 * no live bit. */
oct_device_inline void packet_setup(oct_private const OctKernelGlobals* kg,
                                    oct_private const OctPacketRays* in,
                                    oct_private OctPacket* pk) {
  int32_t valid[OCT_PACKET_LANES];
  int32_t neg[3][OCT_PACKET_LANES];
  for (int l = 0; l < OCT_PACKET_LANES; ++l) {
    OctVec3 org = vec3_make(in->org[0][l], in->org[1][l], in->org[2][l]);
    OctVec3 dir = vec3_make(in->dir[0][l], in->dir[1][l], in->dir[2][l]);
    int ok = (l < (int)in->count) & ray_is_valid(org, dir, in->tmin[l], in->tmax[l]);
    /* Selects, not a branch around two assignments: LLVM vectorizes the loop only so. */
    org = vec3_make(ok ? org.x : 0.0f, ok ? org.y : 0.0f, ok ? org.z : 0.0f);
    dir = vec3_make(ok ? dir.x : 1.0f, ok ? dir.y : 1.0f, ok ? dir.z : 1.0f);
    OctRayState r = trace_ray_setup(kg, org, dir, ok ? in->tmin[l] : 1.0f, ok ? in->tmax[l] : 0.0f);
    OctRayState cell = octree_cell_ray(kg, &r);
    valid[l] = ok ? -1 : 0;
    pk->org[0][l] = cell.org.x;
    pk->org[1][l] = cell.org.y;
    pk->org[2][l] = cell.org.z;
    pk->inv[0][l] = r.inv_dir.x;
    pk->inv[1][l] = r.inv_dir.y;
    pk->inv[2][l] = r.inv_dir.z;
    pk->tmin[l] = r.tmin;
    pk->tmax[l] = r.tmax;
    pk->far_scale[l] = r.far_scale;
    pk->lane_k[0][l] = r.kx;
    pk->lane_k[1][l] = r.ky;
    pk->lane_k[2][l] = r.kz;
    pk->shear[0][l] = r.sx;
    pk->shear[1][l] = r.sy;
    pk->shear[2][l] = r.sz;
    pk->worg[0][l] = r.org.x;
    pk->worg[1][l] = r.org.y;
    pk->worg[2][l] = r.org.z;
    pk->wdir[0][l] = r.dir.x;
    pk->wdir[1][l] = r.dir.y;
    pk->wdir[2][l] = r.dir.z;
    neg[0][l] = r.inv_dir.x < 0.0f ? -1 : 0;
    neg[1][l] = r.inv_dir.y < 0.0f ? -1 : 0;
    neg[2][l] = r.inv_dir.z < 0.0f ? -1 : 0;
  }
  uint32_t live = oct_lane_bits8(valid);
  pk->live = live;
  pk->flip = 0u;
  pk->together = 1u;
  pk->same_axes = 1u;
  pk->k[0] = 0;
  pk->k[1] = 1;
  pk->k[2] = 2;
  if (live == 0u) return;
  /* ordered_flip of every live lane is the first's, axis by axis. */
  for (int a = 0; a < 3; ++a) {
    uint32_t n = oct_lane_bits8(neg[a]) & live;
    if (n != 0u && n != live) pk->together = 0u;
    if (n != 0u) pk->flip |= 1u << a;
  }
  int first = 0;
  while (((live >> first) & 1u) == 0u) ++first;
  int32_t other[OCT_PACKET_LANES];
  for (int a = 0; a < 3; ++a) pk->k[a] = pk->lane_k[a][first];
  for (int l = 0; l < OCT_PACKET_LANES; ++l)
    other[l] = ((pk->lane_k[0][l] != pk->k[0]) | (pk->lane_k[1][l] != pk->k[1]) |
                (pk->lane_k[2][l] != pk->k[2]))
                   ? -1
                   : 0;
  if ((oct_lane_bits8(other) & live) != 0u) pk->same_axes = 0u;
  for (int a = 0; a < 3; ++a)
    for (int l = 0; l < OCT_PACKET_LANES; ++l) pk->sorg[a][l] = pk->worg[pk->k[a]][l];
}

/* Lane l's ray as trace_ray_setup made it, bit for bit, for the tests and walks that run one lane
 * at a time. */
oct_device_inline OctRayState packet_lane_ray(oct_private const OctPacket* pk, int l) {
  OctRayState r;
  r.org = vec3_make(pk->worg[0][l], pk->worg[1][l], pk->worg[2][l]);
  r.dir = vec3_make(pk->wdir[0][l], pk->wdir[1][l], pk->wdir[2][l]);
  r.inv_dir = vec3_make(pk->inv[0][l], pk->inv[1][l], pk->inv[2][l]);
  r.tmin = pk->tmin[l];
  r.tmax = pk->tmax[l];
  r.kx = pk->lane_k[0][l];
  r.ky = pk->lane_k[1][l];
  r.kz = pk->lane_k[2][l];
  r.sx = pk->shear[0][l];
  r.sy = pk->shear[1][l];
  r.sz = pk->shear[2][l];
  r.far_scale = pk->far_scale[l];
  return r;
}

/* ordered_planes of a node for every lane; the near/far choice per axis is the packet's shared
 * sign (pk->flip), which is each lane's own. */
oct_device_inline void packet_planes(float4 box, oct_private const OctPacket* pk,
                                     oct_private OctPacketPlanes* p) {
  float c[3];
  c[0] = box.x;
  c[1] = box.y;
  c[2] = box.z;
  for (int a = 0; a < 3; ++a) {
    int neg = (int)((pk->flip >> a) & 1u);
    for (int l = 0; l < OCT_PACKET_LANES; ++l)
      ordered_axis_planes(c[a], box.w, pk->org[a][l], pk->inv[a][l], neg, pk->far_scale[l],
                          &p->tn[a][0][l], &p->tf[a][0][l], &p->tn[a][1][l], &p->tf[a][1][l]);
  }
}

/* The lanes of `lanes` that enter the child in `octant` (ordered_child_hit) at a distance their
 * cut admits (ordered_may_improve), with each lane's entry distance in enter[]. */
oct_device_inline uint32_t packet_child_lanes(oct_private const OctPacketPlanes* p,
                                              oct_private const OctPacket* pk,
                                              oct_private const float* cut, uint32_t octant,
                                              uint32_t lanes, oct_private float* enter) {
  uint32_t bx = octant & 1u, by = (octant >> 1) & 1u, bz = (octant >> 2) & 1u;
  int32_t hit[OCT_PACKET_LANES];
  float e[OCT_PACKET_LANES];
  for (int l = 0; l < OCT_PACKET_LANES; ++l) {
    int in = ordered_slabs_enter(pk->tmin[l], pk->tmax[l], p->tn[0][bx][l], p->tf[0][bx][l],
                                 p->tn[1][by][l], p->tf[1][by][l], p->tn[2][bz][l], p->tf[2][bz][l],
                                 &e[l]);
    hit[l] = (in & (e[l] <= cut[l])) ? -1 : 0;
  }
  for (int l = 0; l < OCT_PACKET_LANES; ++l) enter[l] = e[l];
  return oct_lane_bits8(hit) & lanes;
}

/* ordered_content_enter for every lane of `in`: the lanes that also meet the child's content box
 * at a distance their cut admits, with enter[] raised to the box's entry; `in` itself where the
 * layout stores no box. */
oct_device_inline uint32_t packet_content_lanes(oct_private const OctKernelGlobals* kg,
                                                oct_private const OctNodeRef* child,
                                                oct_private const OctPacket* pk,
                                                oct_private const float* cut, uint32_t in,
                                                oct_private float* enter) {
  float lo[3], hi[3];
  if (!layout_content_box(kg, child, lo, hi)) return in;
  int32_t hit[OCT_PACKET_LANES];
  float e[OCT_PACKET_LANES];
  for (int l = 0; l < OCT_PACKET_LANES; ++l) {
    float tn[3], tf[3], te;
    ordered_content_axis(lo[0], hi[0], pk->org[0][l], pk->inv[0][l], (int)(pk->flip & 1u),
                         pk->far_scale[l], &tn[0], &tf[0]);
    ordered_content_axis(lo[1], hi[1], pk->org[1][l], pk->inv[1][l], (int)((pk->flip >> 1) & 1u),
                         pk->far_scale[l], &tn[1], &tf[1]);
    ordered_content_axis(lo[2], hi[2], pk->org[2][l], pk->inv[2][l], (int)((pk->flip >> 2) & 1u),
                         pk->far_scale[l], &tn[2], &tf[2]);
    int meets = ordered_slabs_enter(pk->tmin[l], pk->tmax[l], tn[0], tf[0], tn[1], tf[1], tn[2],
                                    tf[2], &te);
    hit[l] = (meets & (te <= cut[l])) ? -1 : 0;
    e[l] = te; /* read again only for the lanes that go on, as the one-ray walk's te */
  }
  for (int l = 0; l < OCT_PACKET_LANES; ++l) enter[l] = e[l];
  return oct_lane_bits8(hit) & in;
}

/* The lanes of `lanes` whose t[l] is a hit (not negative). */
oct_device_inline uint32_t packet_hit_lanes(oct_private const float* t, uint32_t lanes) {
  int32_t lane_hit[OCT_PACKET_LANES];
  for (int l = 0; l < OCT_PACKET_LANES; ++l) lane_hit[l] = t[l] >= 0.0f ? -1 : 0;
  return oct_lane_bits8(lane_hit) & lanes;
}

/* Each lane of `hit` (packet_hit_lanes of the lanes tested) keeps t[l], by the primitive's id
 * (prim_of_slot, read once and only when some lane hit). Most primitives a packet tests are missed
 * by all of its lanes, which a vectorized compare finds before any per-lane branch. The lanes'
 * test counts are added per leaf (traverse_packet). */
oct_device_inline void packet_offer(oct_private const OctKernelGlobals* kg,
                                    oct_private const float* t, int id, uint32_t hit,
                                    oct_private OctHitState* hits) {
  if (hit == 0u) return;
  int prim = prim_of_slot(kg, id);
  for (int l = 0; l < OCT_PACKET_LANES; ++l)
    if ((hit >> l) & 1u) hit_offer(&hits[l], prim, t[l]);
}

/* triangle_intersect of triangle `id` for every lane at once, into t[] (triangle_test8, with
 * each lane's own ray), and the lanes of `lanes` it hit (packet_hit_lanes of t, which the test
 * has at hand). The corners are permuted once to the packet's shared axes; subtracting the
 * permuted origin gives the components triangle_edges takes from p - org. */
oct_device_inline uint32_t packet_triangle(oct_private const OctKernelGlobals* kg,
                                           oct_private const OctPacket* pk, int id, uint32_t lanes,
                                           oct_private float* t) {
  OctVec3 p[3];
  float q[3][3];
  p[0] = vec3_from_float4(oct_fetch(kg, tri_vertices, 3 * id));
  p[1] = vec3_from_float4(oct_fetch(kg, tri_vertices, 3 * id + 1));
  p[2] = vec3_from_float4(oct_fetch(kg, tri_vertices, 3 * id + 2));
  for (int v = 0; v < 3; ++v)
    for (int a = 0; a < 3; ++a) q[v][a] = vec3_get(p[v], pk->k[a]);
  float r[3][3][OCT_PACKET_LANES]; /* [corner][axis][lane]: corner minus the lane's origin */
  for (int v = 0; v < 3; ++v)
    for (int a = 0; a < 3; ++a)
      for (int l = 0; l < OCT_PACKET_LANES; ++l) r[v][a][l] = q[v][a] - pk->sorg[a][l];
  return triangle_test8(r, pk->shear[0], pk->shear[1], pk->shear[2], pk->tmin, pk->tmax, lanes, t);
}

/* prim_test of primitive `id` for the lanes in `lanes`, by prim_intersect's choices: the robust
 * sphere test and the watertight triangle test (when the lanes share their axes) for every lane
 * at once, the others lane by lane. */
oct_device_inline void packet_prim(oct_private const OctKernelGlobals* kg,
                                   oct_private const OctPacket* pk, int id, uint32_t lanes,
                                   oct_private OctHitState* hits) {
  float t[OCT_PACKET_LANES];
  uint32_t hit = 0u;
  int hit_known = 0;
  int all_lanes = 0;
  int is_sphere = 0;
  int sphere = 0;
  if (OCT_HAS_FEATURE(&kg->info, OCT_FEATURE_SPHERES)) {
    sphere = prim_sphere_index(kg, id);
    is_sphere = sphere >= 0;
  }
  if (is_sphere && !OCT_HAS_FEATURE(&kg->info, OCT_ACCURACY_SPHERE_QUADRATIC)) {
    /* As packet_triangle: the line test first, the roots only when some lane's line meets it. */
    float4 sp = oct_fetch(kg, spheres, sphere);
    int32_t meets[OCT_PACKET_LANES];
    for (int l = 0; l < OCT_PACKET_LANES; ++l) {
      float m = sphere_intersect_parts(pk->worg[0][l], pk->worg[1][l], pk->worg[2][l],
                                       pk->wdir[0][l], pk->wdir[1][l], pk->wdir[2][l], pk->tmin[l],
                                       pk->tmax[l], sp, OCT_SPHERE_LINE_ONLY);
      meets[l] = m >= 0.0f ? -1 : 0;
      t[l] = -1.0f;
    }
    if ((oct_lane_bits8(meets) & lanes) != 0u) {
      for (int l = 0; l < OCT_PACKET_LANES; ++l)
        t[l] = sphere_intersect_parts(pk->worg[0][l], pk->worg[1][l], pk->worg[2][l],
                                      pk->wdir[0][l], pk->wdir[1][l], pk->wdir[2][l], pk->tmin[l],
                                      pk->tmax[l], sp, OCT_SPHERE_FULL);
    }
    all_lanes = 1;
  } else if (!is_sphere && pk->same_axes && OCT_HAS_FEATURE(&kg->info, OCT_FEATURE_TRIANGLES) &&
             !OCT_HAS_FEATURE(&kg->info, OCT_ACCURACY_TRI_MT)) {
    hit = packet_triangle(kg, pk, id, lanes, t);
    all_lanes = 1;
    hit_known = 1;
  }
  if (!all_lanes) {
    for (int l = 0; l < OCT_PACKET_LANES; ++l) {
      t[l] = -1.0f;
      if ((lanes >> l) & 1u) {
        OctRayState r = packet_lane_ray(pk, l);
        t[l] = prim_intersect(kg, &r, id);
      }
    }
  }
  packet_offer(kg, t, id, hit_known ? hit : packet_hit_lanes(t, lanes), hits);
}

/* 1 when the triangles of `leaf` are tested by packet_leaf_blocks, eight triangles for one lane at
 * a time: the scene's leaf corners apply (octree/sparse/corners.h), the lanes share their axes,
 * and there are fewer lane-blocks (walking lanes x blocks of eight) than triangles, which
 * packet_prim tests for all eight lanes at once, one triangle at a time. Measured
 * (docs/decisions.md, leaf corners): a leaf reached by a few of the packet's lanes, the bunny's
 * usual case (2.8 of 8 on average), costs those lanes far less as blocks; a leaf that most lanes
 * reach, as the Cornell box's walls are, less as packet_prim's tests. */
oct_device_inline int packet_leaf_in_blocks(oct_private const OctKernelGlobals* kg,
                                            oct_private const OctPacket* pk,
                                            oct_private const OctNodeRef* leaf, uint32_t lanes) {
  if (!pk->same_axes || !sparse_corners_apply(kg)) return 0;
  uint32_t blocks = (leaf->key + 7u) >> 3;
  return oct_popcount(lanes) * blocks < leaf->key;
}

/* The triangles of a sparse leaf (packet_leaf_in_blocks) for every lane of `lanes`: per block of
 * eight of the leaf's references, the corners are read once on the packet's axes, then each
 * walking lane tests the eight at once (sparse_block_test), with the values packet_prim and the
 * one-ray test give each (lane, triangle) pair. The caller counts the tests. */
oct_device_inline void packet_leaf_blocks(oct_private const OctKernelGlobals* kg,
                                          oct_private const OctPacket* pk,
                                          oct_private const OctNodeRef* leaf, uint32_t lanes,
                                          oct_private OctHitState* hits) {
  for (uint32_t b = 0u; b < leaf->key; b += 8u) {
    OctCornerBlock c;
    sparse_corner_block(kg, leaf, b, pk->k[0], pk->k[1], pk->k[2], &c);
    uint32_t in_leaf = sparse_block_mask(leaf, b);
    for (int l = 0; l < OCT_PACKET_LANES; ++l) {
      if (((lanes >> l) & 1u) == 0u) continue;
      float t[OCT_LANES8];
      uint32_t hit =
          sparse_block_test(&c, pk->shear[0][l], pk->shear[1][l], pk->shear[2][l], pk->sorg[0][l],
                            pk->sorg[1][l], pk->sorg[2][l], pk->tmin[l], pk->tmax[l], in_leaf, t);
      if (hit != 0u) sparse_block_offer(kg, leaf, b, hit, t, &hits[l]);
    }
  }
}

/* The closest hit of every live lane of a packet whose lanes walk together (pk->together) into
 * hits[l]. */
oct_device_noinline void traverse_packet(oct_private const OctKernelGlobals* kg,
                                         oct_private const OctPacket* pk,
                                         oct_private OctHitState* hits) {
  OctNodeRef stack[OCT_ORDERED_STACK_SIZE];
  uint32_t stack_lanes[OCT_ORDERED_STACK_SIZE];
  float stack_enter[OCT_ORDERED_STACK_SIZE][OCT_PACKET_LANES];
  float cut[OCT_PACKET_LANES];
  float enter[OCT_PACKET_LANES];
  int top = 0;
  OctNodeRef node;
  uint32_t lanes = 0u;
  if (!layout_root(kg, &node)) return;
  /* The root's cube for every lane at once: box_intersect's slabs on the packet's copy of each
   * lane's cell ray (packet_setup), all three without its early exits, which decide the same. */
  int32_t root_in[OCT_PACKET_LANES];
  for (int l = 0; l < OCT_PACKET_LANES; ++l) {
    float t0 = pk->tmin[l], t1 = pk->tmax[l];
    int in = box_slab(node.box.x - node.box.w, node.box.x + node.box.w, pk->org[0][l],
                      pk->inv[0][l], pk->far_scale[l], &t0, &t1);
    in &= box_slab(node.box.y - node.box.w, node.box.y + node.box.w, pk->org[1][l], pk->inv[1][l],
                   pk->far_scale[l], &t0, &t1);
    in &= box_slab(node.box.z - node.box.w, node.box.z + node.box.w, pk->org[2][l], pk->inv[2][l],
                   pk->far_scale[l], &t0, &t1);
    cut[l] = ordered_cut(hits[l].t);
    root_in[l] = in ? -1 : 0;
  }
  lanes = oct_lane_bits8(root_in) & pk->live;
  for (int l = 0; l < OCT_PACKET_LANES; ++l) hits[l].nodes_visited += (pk->live >> l) & 1u;
  if (lanes == 0u) return;
  for (;;) {
    if (node.kind == OCT_NODE_LEAF) {
      uint32_t tested = 0u;
      if (packet_leaf_in_blocks(kg, pk, &node, lanes)) {
        packet_leaf_blocks(kg, pk, &node, lanes, hits);
        tested = node.key;
      } else {
        for (;; ++tested) {
          int id = layout_leaf_prim(kg, &node, tested);
          if (id < 0) break;
          packet_prim(kg, pk, id, lanes, hits);
        }
      }
      /* Every walking lane tested every primitive of the leaf. */
      for (int l = 0; l < OCT_PACKET_LANES; ++l) {
        hits[l].prims_tested += ((lanes >> l) & 1u) ? tested : 0u;
        cut[l] = ordered_cut(hits[l].t);
      }
    } else if (node.kind == OCT_NODE_INTERNAL) {
      OctPacketPlanes planes;
      packet_planes(node.box, pk, &planes);
      uint32_t present = layout_child_mask(kg, &node);
      for (int i = 7; i >= 0; --i) {
        uint32_t octant = (uint32_t)i ^ pk->flip;
        if (((present >> octant) & 1u) == 0u) continue;
        uint32_t in = packet_child_lanes(&planes, pk, cut, octant, lanes, enter);
        if (in == 0u) continue;
        OctNodeRef c;
        if (!layout_child(kg, &node, octant, &c)) continue;
        if (c.kind != OCT_NODE_LEAF && c.kind != OCT_NODE_INTERNAL) continue;
        in = packet_content_lanes(kg, &c, pk, cut, in, enter);
        if (in == 0u) continue;
        for (int l = 0; l < OCT_PACKET_LANES; ++l) hits[l].nodes_visited += (in >> l) & 1u;
        if (top < OCT_ORDERED_STACK_SIZE) {
          stack[top] = c;
          stack_lanes[top] = in;
          for (int l = 0; l < OCT_PACKET_LANES; ++l) stack_enter[top][l] = enter[l];
          top += 1;
        } else {
          for (int l = 0; l < OCT_PACKET_LANES; ++l)
            if ((in >> l) & 1u) hits[l].flags |= OCT_PIXEL_QUEUE_OVERFLOW;
        }
      }
    }
    /* The next cell where some lane can still find a closer hit, walked for those lanes. */
    for (;;) {
      if (top == 0) return;
      top -= 1;
      int32_t may[OCT_PACKET_LANES];
      for (int l = 0; l < OCT_PACKET_LANES; ++l) may[l] = stack_enter[top][l] <= cut[l] ? -1 : 0;
      lanes = oct_lane_bits8(may) & stack_lanes[top];
      if (lanes != 0u) break;
    }
    node = stack[top];
  }
}

#endif
