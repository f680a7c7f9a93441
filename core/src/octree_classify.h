// Classifying a node's primitives into its children for the octree builder (octree_build.cpp):
// float thresholds that decide exactly as the double tests would, four-lane box tests, and the
// exact tests of octree_cells.cpp only where a primitive straddles children. Every shortcut gives
// the exact tests' answer, so the tree is theirs. Private to core/src.
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <glm/glm.hpp>
#include <limits>
#include <type_traits>

#include "octrace/octree.h"
#include "octree_cells.h"

namespace octrace::cells {

// std::nextafter(f, -INFINITY) and std::nextafter(f, INFINITY) for a float that is not NaN, without
// the library call (a node's classification frame takes up to twelve): one step of the bit
// pattern away from or towards zero, and the smallest subnormal of the right sign from a zero.
inline float next_float_down(float f) {
  if (f == -INFINITY) return f;
  if (f == 0.0f) return -std::numeric_limits<float>::denorm_min();
  std::uint32_t bits;
  std::memcpy(&bits, &f, sizeof bits);
  bits = f > 0.0f ? bits - 1u : bits + 1u;
  std::memcpy(&f, &bits, sizeof f);
  return f;
}

inline float next_float_up(float f) { return -next_float_down(-f); }

// The largest float not above d, and the smallest not below it. For a float x, x <= d exactly
// when x <= float_at_or_below(d), so the candidate tests below can compare float bounds against
// float thresholds and decide exactly what the double comparison would.
inline float float_at_or_below(double d) {
  float f = static_cast<float>(d);
  if (static_cast<double>(f) > d) f = next_float_down(f);
  return f;
}

inline float float_at_or_above(double d) {
  float f = static_cast<float>(d);
  if (static_cast<double>(f) < d) f = next_float_up(f);
  return f;
}

// Octant o lies on side (o >> a) & 1 of axis a. kSideOctants[a][s] is the set of octants (bit o)
// on the sides in s (bit 0: the lower side, bit 1: the upper one).
inline constexpr std::uint8_t kSideOctants[3][4] = {
    {0x00, 0x55, 0xaa, 0xff}, {0x00, 0x33, 0xcc, 0xff}, {0x00, 0x0f, 0xf0, 0xff}};

// Four floats in one vector register, through the GCC and Clang vector extension (SSE on x86,
// NEON on ARM): the classification compares every primitive's box with twelve thresholds, and
// doing that one float at a time was, after the exact tests, the largest cost of the build. Lane
// a holds axis a; lane 3 is unused and masked out wherever it could matter.
using Float4 = float __attribute__((vector_size(16)));
using Int4 = std::int32_t __attribute__((vector_size(16)));

inline Float4 float4(const float (&axes)[3][2], int side) {
  return Float4{axes[0][side], axes[1][side], axes[2][side], 0.0f};
}

// Loads 16 bytes from a corner of a PrimRef: its three coordinates and whatever follows (the next
// corner, or the id), which lands in lane 3.
inline Float4 load_corner(const glm::vec3& v) {
  Float4 out;
  std::memcpy(&out, &v, sizeof out);
  return out;
}

inline Float4 min4(Float4 a, Float4 b) { return a < b ? a : b; }
inline Float4 max4(Float4 a, Float4 b) { return a > b ? a : b; }

// The children (bit o) on the sides that a box reaches, indexed by six bits: bit a for the lower
// side of axis a, bit 3 + a for the upper one.
inline constexpr std::array<std::uint8_t, 64> kReachedOctants = [] {
  std::array<std::uint8_t, 64> t{};
  for (unsigned i = 0; i < 64; ++i) {
    unsigned set = 0xff;
    for (unsigned a = 0; a < 3; ++a) {
      const unsigned sides = ((i >> a) & 1u) | ((i >> (a + 3)) & 1u) << 1;
      set &= (sides & 1u ? kSideOctants[a][1] : 0u) | (sides & 2u ? kSideOctants[a][2] : 0u);
    }
    t[i] = static_cast<std::uint8_t>(set);
  }
  return t;
}();

// What classifying a node's primitives needs to know about its eight children.
struct ChildFrame {
  glm::vec3 centres[8];
  float half = 0.0f;
  // The children's enlarged cubes along each axis, per side (siblings on the same side of an axis
  // share that axis's float interval, since octree_child_centre computes it the same way for
  // each): in double for spheres, and as the equivalent float thresholds for triangles.
  double side_lo[3][2], side_hi[3][2];
  float fside_lo[3][2], fside_hi[3][2];
  // Per child: its centre in double and the half-size its exact triangle test uses
  // (triangle_box_overlap's, computed once here).
  glm::dvec3 dcentres[8];
  double enlarged[8];
  // The children's float cubes themselves, per axis and side.
  float face_lo[3][2], face_hi[3][2];
  // The same in double, as the sphere test computes them (centre -+ half, no margin).
  double dface_lo[3][2], dface_hi[3][2];
  // fside_* and face_* per side, one axis per lane.
  Float4 vside_lo[2], vside_hi[2], vface_lo[2], vface_hi[2];

  ChildFrame(const glm::vec3& centre, float parent_half) {
    for (int o = 0; o < 8; ++o) centres[o] = child_centre(centre, parent_half, o);
    half = parent_half * 0.5f;
    for (int o = 0; o < 8; ++o) {
      dcentres[o] = to_d(centres[o]);
      enlarged[o] = enlarged_half(centres[o], half);
    }
    for (int a = 0; a < 3; ++a) {
      for (int s = 0; s < 2; ++s) {
        const glm::vec3& c = centres[s << a];
        const double h = enlarged[s << a];
        side_lo[a][s] = static_cast<double>(c[a]) - h;
        side_hi[a][s] = static_cast<double>(c[a]) + h;
        fside_lo[a][s] = float_at_or_above(side_lo[a][s]);
        fside_hi[a][s] = float_at_or_below(side_hi[a][s]);
        face_lo[a][s] = c[a] - half;
        face_hi[a][s] = c[a] + half;
        dface_lo[a][s] = dcentres[s << a][a] - static_cast<double>(half);
        dface_hi[a][s] = dcentres[s << a][a] + static_cast<double>(half);
      }
    }
    for (int s = 0; s < 2; ++s) {
      vside_lo[s] = float4(fside_lo, s);
      vside_hi[s] = float4(fside_hi, s);
      vface_lo[s] = float4(face_lo, s);
      vface_hi[s] = float4(face_hi, s);
    }
  }
};

inline bool at_most_one(unsigned set) { return (set & (set - 1)) == 0; }

// The child whose closed float cube holds the point, as a one-bit set, or 0 for a point outside
// the node. A point on a plane between two children is given to the upper one only: callers
// need one child that holds it, not all. No branches: the answers are close to random for the
// straddling primitives this is asked about, and branches on them mispredict.
inline unsigned child_holding(const ChildFrame& f, Float4 x) {
  const Int4 upper = x >= f.vface_lo[1];
  const Int4 inside = (x >= f.vface_lo[0]) & (x <= f.vface_hi[1]) & (upper | (x <= f.vface_hi[0]));
  const Int4 octant = upper & Int4{1, 2, 4, 0};
  return static_cast<unsigned>(inside[0] & inside[1] & inside[2] & 1)
         << (octant[0] | octant[1] | octant[2]);
}

// A primitive as the levels' lists carry it: its id and its geometry, copied from the scene, so
// that classifying a list reads it in order instead of the scene at random (the lists hold
// ascending but scattered ids, and a cache miss per primitive cost more than the tests).
// Triangles keep their three corners, spheres their centre in v[0] and radius in v[1].x.
struct PrimRef {
  glm::vec3 v[3];
  std::uint32_t id;
};
static_assert(std::is_trivially_default_constructible_v<PrimRef>);

// Whether the builder has a copy of the classification for AVX2 (x86-64, GCC or Clang): there the
// exact triangle tests run four at a time, elsewhere two at a time; both give the same answers.
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define OCTRACE_CLASSIFY_AVX2 1
#else
#define OCTRACE_CLASSIFY_AVX2 0
#endif

// Whether this CPU (and its operating system) runs AVX2 code.
inline bool cpu_has_avx2() {
#if OCTRACE_CLASSIFY_AVX2
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2") != 0;
#else
  return false;
#endif
}

// Decides which children of a node list each primitive.
class Classifier {
 public:
  // wide: use the AVX2 copy; the caller asks cpu_has_avx2 (OctreeBuildOptions::isa).
  Classifier(std::size_t triangles, bool wide)
      : triangles_(triangles), wide_(wide && OCTRACE_CLASSIFY_AVX2) {}

  // The children (bit o for octant o) that list each of the n primitives from p on, into
  // sets[0..n): the exact tests' answers, which the shortcuts give where they decide.
  void children(const ChildFrame& f, const PrimRef* p, std::uint32_t n, std::uint8_t* sets) const {
#if OCTRACE_CLASSIFY_AVX2
    if (wide_) return children_avx2(f, p, n, sets);
#endif
    children_in<Double2>(f, p, n, sets);
  }

 private:
#if OCTRACE_CLASSIFY_AVX2
  __attribute__((target("avx2"))) void children_avx2(const ChildFrame& f, const PrimRef* p,
                                                     std::uint32_t n, std::uint8_t* sets) const {
    children_in<Double4>(f, p, n, sets);
  }
#endif

  // children with the exact triangle tests left after the shortcuts collected over a batch of
  // primitives and run kLanes<D> at a time, each lane its own triangle and child, so that no lane
  // idles where a triangle has fewer of them (most have one to three). Inlined into each copy,
  // which compiles it for its instruction set.
  template <class D>
  [[gnu::always_inline]] void children_in(const ChildFrame& f, const PrimRef* p, std::uint32_t n,
                                          std::uint8_t* sets) const {
    constexpr std::uint32_t kBatch = 64;
    constexpr int kN = kLanes<D>;
    std::uint8_t test_prim[8 * kBatch], test_child[8 * kBatch];
    for (std::uint32_t b = 0; b < n; b += kBatch) {
      const std::uint32_t e = std::min(n, b + kBatch);
      std::uint32_t tests = 0;
      for (std::uint32_t i = b; i < e; ++i) {
        unsigned rest = 0;
        const unsigned s = p[i].id < triangles_ ? triangle_shortcuts(f, p[i], rest)
                                                : sphere_children(f, p[i].v[0], p[i].v[1].x);
        sets[i] = static_cast<std::uint8_t>(s);
        for (; rest != 0; rest &= rest - 1) {
          test_prim[tests] = static_cast<std::uint8_t>(i - b);
          test_child[tests++] = static_cast<std::uint8_t>(std::countr_zero(rest));
        }
      }
      for (std::uint32_t t = 0; t < tests; t += kN) {
        // Lanes past the last test run the last test again.
        std::uint32_t at[kN];
        PointN<D> corner[3] = {};
        D cx = {}, cy = {}, cz = {}, h = {};
        for (int l = 0; l < kN; ++l) {
          at[l] = std::min(t + static_cast<std::uint32_t>(l), tests - 1);
          const PrimRef& r = p[b + test_prim[at[l]]];
          const int o = test_child[at[l]];
          for (int k = 0; k < 3; ++k) {
            corner[k].x[l] = r.v[k].x;
            corner[k].y[l] = r.v[k].y;
            corner[k].z[l] = r.v[k].z;
          }
          cx[l] = f.dcentres[o].x;
          cy[l] = f.dcentres[o].y;
          cz[l] = f.dcentres[o].z;
          h[l] = f.enlarged[o];
        }
        const unsigned lanes = sat_triangle_cubes(corner[0], corner[1], corner[2], cx, cy, cz, h);
        for (int l = 0; l < kN; ++l)
          sets[b + test_prim[at[l]]] |=
              static_cast<std::uint8_t>((lanes >> l & 1u) << test_child[at[l]]);
      }
    }
  }

 private:
  // A triangle's children as far as the shortcuts decide them; `rest` gets the children that
  // still need the exact test. A box that reaches one child only needs no exact test: whatever
  // part of the primitive lies in the parent lies in that child, so listing it is conservative
  // either way.
  static unsigned triangle_shortcuts(const ChildFrame& f, const PrimRef& p, unsigned& rest) {
    const Float4 v0 = load_corner(p.v[0]), v1 = load_corner(p.v[1]), v2 = load_corner(p.v[2]);
    // The triangle's bounds are exact (minimum and maximum of floats), so comparing them with the
    // float thresholds decides what the double comparison would. No branches, as above.
    const Float4 lo = min4(min4(v0, v1), v2), hi = max4(max4(v0, v1), v2);
    const Int4 lower = (lo <= f.vside_hi[0]) & (hi >= f.vside_lo[0]);
    const Int4 upper = (lo <= f.vside_hi[1]) & (hi >= f.vside_lo[1]);
    const Int4 bits = (lower & Int4{1, 2, 4, 0}) | (upper & Int4{8, 16, 32, 0});
    const unsigned candidates = kReachedOctants[static_cast<unsigned>(bits[0] | bits[1] | bits[2])];
    rest = 0;
    if (at_most_one(candidates)) return candidates;
    // A child that holds a corner of the triangle in its float cube overlaps it by at least the
    // margin, far more than the exact test's rounding, so that test would say yes: no need to run
    // it.
    const unsigned holding = child_holding(f, v0) | child_holding(f, v1) | child_holding(f, v2);
    rest = candidates & ~holding;
    return candidates & holding;
  }

  static unsigned sphere_children(const ChildFrame& f, const glm::vec3& centre, float radius) {
    const glm::dvec3 c = to_d(centre);
    const double r = std::fabs(static_cast<double>(radius));
    unsigned candidates = 0xff;
    // Bitwise operators instead of && and ?:, so that the answers, close to random for the
    // straddling spheres, are not branched on.
    for (int a = 0; a < 3; ++a) {
      const double lo = c[a] - r, hi = c[a] + r;
      const unsigned s = (static_cast<unsigned>(lo <= f.side_hi[a][0]) &
                          static_cast<unsigned>(hi >= f.side_lo[a][0])) |
                         (static_cast<unsigned>(lo <= f.side_hi[a][1]) &
                          static_cast<unsigned>(hi >= f.side_lo[a][1]))
                             << 1;
      candidates &= kSideOctants[a][s];
    }
    if (at_most_one(candidates)) return candidates;
    // The exact test adds (lo - x)^2 on an axis where the centre x lies below the cube's lower
    // face lo (and (x - hi)^2 above the upper one) to a sum of such non-negative terms, and
    // rounding is monotonic: where that difference, computed as the test computes it, is at least
    // r, the sum is at least r * r and the test says no. Such sides drop out before any test (in
    // the thesis's cloud, the neighbours that a sphere only touches). What is left is tested; a
    // single child left is tested too, since more than one reached the enlarged cubes above.
    for (int a = 0; a < 3; ++a) {
      unsigned s = 0;
      for (int side = 0; side < 2; ++side) {
        const double lo = f.dface_lo[a][side], hi = f.dface_hi[a][side];
        const unsigned out =
            (static_cast<unsigned>(c[a] < lo) & static_cast<unsigned>(lo - c[a] >= r)) |
            (static_cast<unsigned>(c[a] > hi) & static_cast<unsigned>(c[a] - hi >= r));
        s |= (out ^ 1u) << side;
      }
      candidates &= kSideOctants[a][s];
    }
    // sphere_box_overlap for each candidate, two at a time (sphere_cubes2: the same expressions).
    unsigned result = 0;
    const Double2 h{static_cast<double>(f.half), static_cast<double>(f.half)};
    for (unsigned rest = candidates; rest != 0;) {
      const int o0 = std::countr_zero(rest);
      rest &= rest - 1;
      const int o1 = rest != 0 ? std::countr_zero(rest) : o0;
      rest &= rest - 1;
      const unsigned lanes = sphere_cubes2(c, r, Double2{f.dcentres[o0].x, f.dcentres[o1].x},
                                           Double2{f.dcentres[o0].y, f.dcentres[o1].y},
                                           Double2{f.dcentres[o0].z, f.dcentres[o1].z}, h);
      result |= (lanes & 1u) << o0 | (lanes >> 1) << o1;
    }
    return result;
  }

  std::size_t triangles_;
  bool wide_;
};

}  // namespace octrace::cells
