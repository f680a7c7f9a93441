// The sparse layout's content boxes (core/kernel/octree/sparse/format.h, OctSparseBounds) from a
// prepared scene's sparse nodes, leaf references and geometry: a leaf's box around its
// primitives, an internal node's around its children's, clipped to the node's cube, in steps of
// 2 half / 255 from the cube's lower corner, rounded outward with one step to spare.
//
// Why it is safe to cull with them: the traversal enters a child only where the ray meets its box
// (octree/traverse_ordered.h, ordered_content_enter). A hit the child can give at a point inside
// its cube lies on one of its primitives there, so inside the exact bounds computed here (from the
// same float corners the kernel tests, in double, relative to the tree's origin as the kernel's
// cells are); a hit outside the cube is also given by the cell that holds it. Each stored box is
// decoded with the kernel's own function (sparse_bound_at) and kept only when it holds the exact
// bounds with half a step to spare on every side that is not the cube's own face, which is far
// more than the rounding of the kernel's slab distances (a step is 1/255 of the cube). The cube's
// faces (steps 0 and 255) decode to the cube's planes bit for bit, which the kernel's cell test
// already treats robustly.
#include <algorithm>
#include <bit>
#include <cmath>
#include <vector>

#include "../fresh_memory.h"
#include "../parallel_fill.h"
#include "octrace/host_kernel.h"
#include "octrace/prepared_scene.h"

namespace octrace {

namespace {

struct ExactBox {
  double lo[3] = {INFINITY, INFINITY, INFINITY};
  double hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  void add(double x, double y, double z, double r) {
    const double p[3] = {x, y, z};
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], p[a] - r);
      hi[a] = std::max(hi[a], p[a] + r);
    }
  }
  void add(const ExactBox& b) {
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], b.lo[a]);
      hi[a] = std::max(hi[a], b.hi[a]);
    }
  }
};

// The steps [qlo, qhi] of one axis of a cube with centre c and half-size h (its faces exact floats,
// the builder's dyadic grid), steps of `step` (per_step = 1 / step), for exact bounds [lo, hi] in
// the same frame. Bounds that are empty in the cube (a primitive listed only through the builder's
// overlap margin) get the whole cube.
void quantize_axis(double lo, double hi, float c, float h, double step, double per_step,
                   std::uint32_t& qlo, std::uint32_t& qhi) {
  const double base = static_cast<double>(c) - static_cast<double>(h);
  const double top = static_cast<double>(c) + static_cast<double>(h);
  lo = std::max(lo, base);
  hi = std::min(hi, top);
  if (!(lo <= hi)) {
    qlo = 0;
    qhi = 255;
    return;
  }
  // Steps from the corner, in [0, 255]: a conversion truncates, which is floor there (std::floor
  // and std::ceil are library calls on baseline x86-64, and showed in the small scenes' builds).
  const double fl = (lo - base) * per_step, fh = (hi - base) * per_step;
  const auto tl = static_cast<std::int64_t>(fl), th = static_cast<std::int64_t>(fh);
  const std::int64_t l = tl - 1, u = th + (static_cast<double>(th) < fh ? 1 : 0) + 1;
  qlo = l <= 0 ? 0u : static_cast<std::uint32_t>(l);
  qhi = u >= 255 ? 255u : static_cast<std::uint32_t>(u);
  // The kernel's decoding must leave half a step to spare; one step was added for that, and this
  // checks it (widening further should rounding ever eat it).
  while (qlo > 0 && !(static_cast<double>(sparse_bound_at(c, h, qlo)) <= lo - 0.5 * step)) --qlo;
  while (qhi < 255 && !(static_cast<double>(sparse_bound_at(c, h, qhi)) >= hi + 0.5 * step)) ++qhi;
}

OctSparseBounds quantize(const ExactBox& b, const float4& cube) {
  const float c[3] = {cube.x, cube.y, cube.z};
  const double side = 2.0 * static_cast<double>(cube.w);
  const double step = side / 255.0, per_step = 255.0 / side;
  OctSparseBounds q{0u, 0u};
  for (int a = 0; a < 3; ++a) {
    std::uint32_t lo = 0, hi = 255;
    quantize_axis(b.lo[a], b.hi[a], c[a], cube.w, step, per_step, lo, hi);
    q.lo |= lo << (8 * a);
    q.hi |= hi << (8 * a);
  }
  return q;
}

// A primitive's bounds in the tree's frame, in float, rounded outward (a triangle's corners minus
// the tree's origin are exact floats, octree_cells.cpp; a sphere's centre +- radius is not).
struct PrimBox {
  float lo[3], hi[3];
};

PrimBox prim_box(const PreparedScene& scene, std::size_t id, std::size_t first_sphere,
                 const double* origin) {
  ExactBox b;
  if (id >= first_sphere && id - first_sphere < scene.spheres.size()) {
    const float4& s = scene.spheres[id - first_sphere];
    b.add(s.x - origin[0], s.y - origin[1], s.z - origin[2], std::fabs(static_cast<double>(s.w)));
  } else if (3 * id + 2 < scene.tri_vertices.size()) {
    for (int c = 0; c < 3; ++c) {
      const float4& v = scene.tri_vertices[3 * id + c];
      b.add(v.x - origin[0], v.y - origin[1], v.z - origin[2], 0.0);
    }
  }
  PrimBox p;
  for (int a = 0; a < 3; ++a) {
    const auto lo = static_cast<float>(b.lo[a]), hi = static_cast<float>(b.hi[a]);
    p.lo[a] = static_cast<double>(lo) <= b.lo[a] ? lo : std::nextafter(lo, -INFINITY);
    p.hi[a] = static_cast<double>(hi) >= b.hi[a] ? hi : std::nextafter(hi, INFINITY);
  }
  return p;
}

// One walk down the tree: the cube of each node from its parent's, and its exact bounds from its
// children's or its primitives', written out bottom-up as each node's box. No per-node temporary
// arrays: on the development VM the first touch of a fresh megabyte cost more than the whole pass.
struct BoundsWalk {
  const PreparedScene& scene;
  std::size_t nodes;
  std::size_t prim_count;
  std::uint32_t ref_narrow;  // OctSparseParams.ref_narrow, at most 2
  std::size_t refs;          // leaf references its buffer holds
  const PrimBox* prims;      // by primitive id
  OctSparseBounds* out;

  ExactBox leaf(const OctSparseNode& n) const {
    ExactBox b;
    const std::uint32_t count = n.meta & ~OCT_SPARSE_LEAF_BIT;
    for (std::uint32_t i = 0; i < count; ++i) {
      const std::size_t r = std::size_t{n.first} + i;
      if (r >= refs) break;
      const std::int32_t id = sparse_ref_at(scene, ref_narrow, r);
      if (id < 0 || static_cast<std::size_t>(id) >= prim_count) continue;
      const PrimBox& p = prims[id];
      b.add(ExactBox{{p.lo[0], p.lo[1], p.lo[2]}, {p.hi[0], p.hi[1], p.hi[2]}});
    }
    return b;
  }

  // The node's exact bounds; writes its box and its subtree's.
  ExactBox node(std::size_t k, const float4& cube, int depth) const {
    const OctSparseNode& n = scene.sparse_nodes[k];
    ExactBox b;
    if (n.meta & OCT_SPARSE_LEAF_BIT) {
      b = leaf(n);
    } else {
      std::size_t child[8];
      float4 child_cube[8];
      int count = 0;
      std::size_t at = n.first;
      for (std::uint32_t o = 0; o < 8u; ++o) {
        if (((n.meta >> o) & 1u) == 0u || at >= nodes) continue;
        child[count] = at++;
        child_cube[count++] = sparse_child_box(cube, o);
      }
      // The top levels' subtrees as tasks, so that a large tree's pass uses TBB's threads; a
      // small tree's stays on this one.
      if (depth < 2 && nodes >= kFillGrain / 2) {
        ExactBox part[8];
        for_blocks(
            static_cast<std::size_t>(count),
            [&](std::size_t c) { part[c] = node(child[c], child_cube[c], depth + 1); }, 1);
        for (int c = 0; c < count; ++c) b.add(part[c]);
      } else {
        for (int c = 0; c < count; ++c) b.add(node(child[c], child_cube[c], depth + 1));
      }
    }
    out[k] = quantize(b, cube);
    return b;
  }
};

}  // namespace

HostBuffer<OctSparseBounds> sparse_bounds_of(const PreparedScene& scene) {
  const OctSceneInfo& info = scene.info;
  const std::size_t nodes =
      std::min<std::size_t>(info.sparse.node_count, scene.sparse_nodes.size());
  if (nodes == 0) return {OctSparseBounds{0u, 0u}};
  HostBuffer<OctSparseBounds> out = sized_for_filling<OctSparseBounds>(nodes);
  // A node the walk does not reach (a link out of range, which check_sparse_links reports) keeps
  // the whole cube.
  std::fill(out.begin(), out.end(), OctSparseBounds{0u, 0xffffffu});
  // Each primitive's box once (a primitive is listed by two to four leaves on average), on memory
  // that the next build reuses (fresh_memory.h).
  const std::size_t first_sphere = info.prim_count - std::min(info.sphere_count, info.prim_count);
  const double origin[3] = {info.root_origin.x, info.root_origin.y, info.root_origin.z};
  const std::size_t prim_count = std::min<std::size_t>(info.prim_count, scene.prims.size());
  HugePageResource pages;
  ScratchArray<PrimBox> prims(&pages, prim_count);
  prims.reset(prim_count);
  for_blocks(prim_count,
             [&](std::size_t id) { prims[id] = prim_box(scene, id, first_sphere, origin); });
  // A width or a reference count out of range, which check_prepared_scene reports, reads fewer
  // references.
  const std::uint32_t narrow = std::min(info.sparse.ref_narrow, 2u);
  const std::size_t refs =
      std::min<std::size_t>(info.sparse.prim_refs, sparse_ref_capacity(scene, narrow));
  const BoundsWalk walk{scene, nodes, prim_count, narrow, refs, prims.data(), out.data()};
  walk.node(0, info.root_box, 0);
  return out;
}

}  // namespace octrace
