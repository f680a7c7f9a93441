// The geometry of the octree's cells, shared by the builder's files: where the root cube goes, and
// the conservative tests of primitives against a cell (core/src/octree_cells.cpp).
//
// Conservativeness is the invariant everything else rests on: the kernel tests rays against the
// float cubes stored in the nodes, and a primitive the ray can reach inside a cell must be listed
// by that cell, or the traversal misses it. Two measures keep it. The root cube sits on a dyadic
// grid (root_cube) so that every node's float cube is exact and the cells tile without cracks.
// And the overlap tests run in double against the node's cube enlarged by a small relative
// margin, which puts any remaining rounding (in the kernel's primitive tests, in the tests here)
// on the side of listing a primitive once too often, never once too few.
//
// Cubes, margins and the primitives the builder classifies are all relative to the tree's origin
// (tree_origin), so a scene far from the world origin gets the tree it would get in place: float
// cells as fine as in place, and margins of the same size.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <glm/glm.hpp>

namespace octrace::cells {

struct DBox {
  glm::dvec3 lo{0.0};
  glm::dvec3 hi{0.0};
};

inline glm::dvec3 to_d(const glm::vec3& v) { return glm::dvec3(v.x, v.y, v.z); }

// The tests below are defined here, inline, so that the builder's classification
// (octree_classify.h) runs the same tests as triangle_box_overlap without a call per test and with
// each child's enlarged half-size computed once per node; the answers are the same bit for bit.
//
// Overlap tests use the node's cube grown by this fraction of (half + |centre|), some sixteen
// times the float rounding of a coordinate of that size (6e-8 relative). The cubes themselves are
// exact; the margin absorbs rounding in the kernel's ray-primitive tests, whose hit points may lie
// a few ulps off the primitive, and keeps this file correct should a cube ever not be exact.
// The centre is relative to the tree's origin (tree_origin): the kernel's rounding depends on the
// distances between a ray's origin and the primitives, not on where the two lie in the world, so
// a margin that grew with the world coordinates was the size of whole cells for a small scene far
// from the world origin (1e-2 at 1e4, where the bunny's depth-5 cells are 6e-3 wide: 180 times
// the leaf references of the same mesh in place).
inline constexpr double kOverlapRelativeMargin = 1e-6;

inline double max_abs(const glm::vec3& v) {
  return std::max({std::fabs(static_cast<double>(v.x)), std::fabs(static_cast<double>(v.y)),
                   std::fabs(static_cast<double>(v.z))});
}

// Separating-axis test (Akenine-Moller 2001) of a triangle against a cube at the origin with
// half-size h: the three box normals, the triangle's plane, and the nine cross products of box
// axes and triangle edges. The cross products with a unit axis are written out (x cross e is
// (0, -e.z, e.y)), and "the least projection exceeds r" as "every projection does"; each
// projection and radius is the same floating-point expression as the general cross and dot
// products give, without their multiplications by zero, so the answers are those of the general
// form bit for bit. A degenerate triangle keeps the axes that are non-zero, so a segment or a
// point is tested as such and never rejected wrongly.
inline bool sat_triangle_cube(const glm::dvec3& v0, const glm::dvec3& v1, const glm::dvec3& v2,
                              double h) {
  // Whether the projections p0..p2 lie all beyond r or all beyond -r. Bitwise operators, so that
  // the test is branch-free; the caller branches once on its result.
  const auto separated = [](double p0, double p1, double p2, double r) {
    return ((p0 > r) & (p1 > r) & (p2 > r)) | ((p0 < -r) & (p1 < -r) & (p2 < -r));
  };
  for (int a = 0; a < 3; ++a)
    if (separated(v0[a], v1[a], v2[a], h)) return false;
  const glm::dvec3 edges[3] = {v1 - v0, v2 - v1, v0 - v2};
  const glm::dvec3 n = glm::cross(edges[0], edges[1]);
  if (!(std::fabs(glm::dot(n, v0)) <= h * (std::fabs(n.x) + std::fabs(n.y) + std::fabs(n.z))))
    return false;
  for (const glm::dvec3& e : edges) {
    if (separated(e.y * v0.z - e.z * v0.y, e.y * v1.z - e.z * v1.y, e.y * v2.z - e.z * v2.y,
                  h * (std::fabs(e.z) + std::fabs(e.y))))
      return false;
    if (separated(e.z * v0.x - e.x * v0.z, e.z * v1.x - e.x * v1.z, e.z * v2.x - e.x * v2.z,
                  h * (std::fabs(e.z) + std::fabs(e.x))))
      return false;
    if (separated(e.x * v0.y - e.y * v0.x, e.x * v1.y - e.y * v1.x, e.x * v2.y - e.y * v2.x,
                  h * (std::fabs(e.y) + std::fabs(e.x))))
      return false;
  }
  return true;
}

// Two doubles in one vector register (SSE2 on x86-64, NEON on ARM64), through the GCC and Clang
// vector extension, and the lane masks their comparisons give; and four, for the builder's AVX2
// copy of the classification (octree_classify.h), where the CPU has it.
using Double2 = double __attribute__((vector_size(16)));
using Mask2 = std::int64_t __attribute__((vector_size(16)));
using Double4 = double __attribute__((vector_size(32)));

// The lanes of a vector of doubles, and the mask type its comparisons give.
template <class D>
inline constexpr int kLanes = static_cast<int>(sizeof(D) / sizeof(double));
template <class D>
using MaskOf = decltype(D{} < D{});

// Always inlined, as everything below that takes a vector: a copy made out of line would be
// compiled for the baseline instruction set, which passes a four-double vector in memory. GCC
// warns (-Wpsabi) about that ABI at each such signature even when every call is inlined, which
// they are. GCC gives it for a template at the end of the file that instantiates it, so it is off
// from here to the end of each file that includes this header (private to core/src, and no function
// of octrace's interface takes such a vector).
#pragma GCC diagnostic ignored "-Wpsabi"
template <class D>
[[gnu::always_inline]] inline D abs_lanes(D v) {
  MaskOf<D> bits;
  std::memcpy(&bits, &v, sizeof v);
  bits &= INT64_MAX;
  std::memcpy(&v, &bits, sizeof v);
  return v;
}

// Per lane: whether the projections p0..p2 lie all beyond r or all beyond -r.
template <class D>
[[gnu::always_inline]] inline MaskOf<D> separated_lanes(D p0, D p1, D p2, D r) {
  return ((p0 > r) & (p1 > r) & (p2 > r)) | ((p0 < -r) & (p1 < -r) & (p2 < -r));
}

// One point per lane.
template <class D>
struct PointN {
  D x, y, z;
};

// sat_triangle_cube for kLanes<D> (triangle, cube) pairs at once, lane l holding triangle l's
// corners a, b, c and cube l's centre (cx, cy, cz) and half-size h: bit l of the result is set when
// sat_triangle_cube(a_l - c_l, b_l - c_l, c_l - c_l, h_l) would return true. Each lane evaluates
// the same floating-point expressions in the same order (the differences, glm's cross and dot
// products as they are written in glm, each projection and radius), only all of them instead of
// stopping at the first separating axis: the octree builder runs this test for most primitives
// that straddle a node's children, and there the scalar test's early exits mispredicted and took a
// third of a small scene's build. tests/test_octree_exact.cpp checks that the builder's trees are
// those of the scalar test, with two lanes and with four.
template <class D>
[[gnu::always_inline]] inline unsigned sat_triangle_cubes(const PointN<D>& a, const PointN<D>& b,
                                                          const PointN<D>& c, D cx, D cy, D cz,
                                                          D h) {
  const D v0x = a.x - cx, v0y = a.y - cy, v0z = a.z - cz;
  const D v1x = b.x - cx, v1y = b.y - cy, v1z = b.z - cz;
  const D v2x = c.x - cx, v2y = c.y - cy, v2z = c.z - cz;
  MaskOf<D> sep = separated_lanes(v0x, v1x, v2x, h) | separated_lanes(v0y, v1y, v2y, h) |
                  separated_lanes(v0z, v1z, v2z, h);
  const D ex[3] = {v1x - v0x, v2x - v1x, v0x - v2x};
  const D ey[3] = {v1y - v0y, v2y - v1y, v0y - v2y};
  const D ez[3] = {v1z - v0z, v2z - v1z, v0z - v2z};
  // glm::cross(edges[0], edges[1]) and glm::dot(n, v0).
  const D nx = ey[0] * ez[1] - ey[1] * ez[0];
  const D ny = ez[0] * ex[1] - ez[1] * ex[0];
  const D nz = ex[0] * ey[1] - ex[1] * ey[0];
  const D d = nx * v0x + ny * v0y + nz * v0z;
  // !(|d| <= r) in the scalar test, so a NaN separates here too.
  sep |= ~(abs_lanes(d) <= h * (abs_lanes(nx) + abs_lanes(ny) + abs_lanes(nz)));
  for (int k = 0; k < 3; ++k) {
    const D x = ex[k], y = ey[k], z = ez[k];
    sep |= separated_lanes(y * v0z - z * v0y, y * v1z - z * v1y, y * v2z - z * v2y,
                           h * (abs_lanes(z) + abs_lanes(y)));
    sep |= separated_lanes(z * v0x - x * v0z, z * v1x - x * v1z, z * v2x - x * v2z,
                           h * (abs_lanes(z) + abs_lanes(x)));
    sep |= separated_lanes(x * v0y - y * v0x, x * v1y - y * v1x, x * v2y - y * v2x,
                           h * (abs_lanes(y) + abs_lanes(x)));
  }
  unsigned bits = 0;
  for (int l = 0; l < kLanes<D>; ++l) bits |= static_cast<unsigned>(sep[l] == 0) << l;
  return bits;
}

// sphere_box_overlap's test (Arvo's, strict: octree_cells.cpp) for two cubes at once, lane l of
// (cx, cy, cz) and h being cube l's centre and half-size, for the sphere (c, r) with r already
// |radius|: bit l of the result is set when that test says the sphere overlaps cube l. The same
// expressions lane by lane; an axis on which the centre lies inside the cube adds 0.0 where the
// scalar test adds nothing, which changes no sum of non-negative terms.
inline unsigned sphere_cubes2(const glm::dvec3& c, double r, Double2 cx, Double2 cy, Double2 cz,
                              Double2 h) {
  const auto term = [&](double x, Double2 centre) {
    const Double2 lo = centre - h, hi = centre + h;
    const Double2 below = lo - x, above = x - hi;
    return x < lo ? below * below : (x > hi ? above * above : Double2{0.0, 0.0});
  };
  const Double2 d2 = term(c.x, cx) + term(c.y, cy) + term(c.z, cz);
  const Mask2 inside = d2 < r * r;
  return static_cast<unsigned>((inside[0] != 0) | (inside[1] != 0) << 1);
}

// octree_child_centre (octrace/octree.h), inline for the builder's loops; the public function
// returns this.
inline glm::vec3 child_centre(const glm::vec3& centre, float half, int octant) {
  const float q = half * 0.5f;
  return glm::vec3((octant & 1) ? centre.x + q : centre.x - q,
                   (octant & 2) ? centre.y + q : centre.y - q,
                   (octant & 4) ? centre.z + q : centre.z - q);
}

// The half-size of the cube the overlap tests use for a node: the float cube, in double, grown by
// the overlap margin.
inline double enlarged_half(const glm::vec3& centre, float half) {
  const double h = static_cast<double>(half);
  return h + kOverlapRelativeMargin * (h + max_abs(centre));
}

// The origin of the tree's cells for a scene with bounds `all`: per axis zero where the scene lies
// near the world origin on that axis, else a float near the scene's centre such that every
// coordinate of the scene minus it is exact in float (see octree_cells.cpp). Throws Error for
// non-finite bounds.
glm::vec3 tree_origin(const DBox& all);

// Places the root cube around `all` (the bounds of every primitive, relative to the tree's
// origin, `origin`): see octree_cells.cpp. Throws Error for non-finite bounds.
void root_cube(const DBox& all, const glm::vec3& origin, int max_depth, glm::vec3& centre,
               float& half);

}  // namespace octrace::cells
