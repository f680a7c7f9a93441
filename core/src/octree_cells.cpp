#include "octree_cells.h"

#include <algorithm>
#include <cmath>

#include "octrace/error.h"
#include "octrace/octree.h"

namespace octrace {

namespace cells {

namespace {

// The root cube is the bounds' cube grown by this relative amount, so that primitives on the
// scene's boundary lie strictly inside it and no ray test at the root ever grazes them.
constexpr double kRootRelativeMargin = 1e-4;

// Arvo's test: the squared distance from the sphere's centre to the cube against r squared,
// strict (see sphere_box_overlap).
bool arvo_sphere_cube_strict(const glm::dvec3& c, double r, const glm::dvec3& bc, double h) {
  double d2 = 0.0;
  for (int a = 0; a < 3; ++a) {
    const double lo = bc[a] - h, hi = bc[a] + h;
    if (c[a] < lo)
      d2 += (lo - c[a]) * (lo - c[a]);
    else if (c[a] > hi)
      d2 += (c[a] - hi) * (c[a] - hi);
  }
  return d2 < r * r;
}

bool triangle_cube(const glm::vec3& centre, float half, const glm::vec3& a, const glm::vec3& b,
                   const glm::vec3& c) {
  const glm::dvec3 bc = to_d(centre);
  return sat_triangle_cube(to_d(a) - bc, to_d(b) - bc, to_d(c) - bc, enlarged_half(centre, half));
}

bool sphere_cube(const glm::vec3& centre, float half, const glm::vec3& sc, float r) {
  return arvo_sphere_cube_strict(to_d(sc), std::fabs(static_cast<double>(r)), to_d(centre),
                                 static_cast<double>(half));
}

}  // namespace

// The root cube: centred on the primitives' bounds, half the largest extent, grown so that every
// primitive lies strictly inside it, and placed on a dyadic grid so that every node's float cube is
// exact.
//
// Why the grid: a node's faces are centre +- half in float. With arbitrary values each face is
// rounded on its own, so the upper face of one cell and the lower face of its neighbour can differ
// by an ulp, leaving a crack between them (or an overlap). A ray lying in that plane, such as an
// axis-aligned ray through the middle of the scene, then misses both cells' box tests and the
// primitives behind the crack. Instead, every centre and face of every level down to max_depth is
// made an integer multiple of one power of two u, small enough in magnitude (below 2^24 u) to be a
// float: then octree_child_centre's additions and the kernel's centre +- half are exact, siblings
// share their faces bit for bit, and children tile their parent. The cost is a cube up to
// (2^max_depth + 1) u larger than the tight one, where u is about (|centre| + half) / 2^24: a
// relative 2^-13 at depth 10. The centre is relative to the tree's origin (tree_origin), so a
// scene far from the world origin pays no more than one in place.
// The cube for a grid-aligned scene, when it exists: anchored at the bounds' low corner, with the
// smallest power-of-two side that covers them, and exact in float down to max_depth (the low
// corner a multiple of the finest half-size, every coordinate below 2^24 of those units). The
// thesis's cloud (integer bounds, unit cells) then has the scene's own grid cells as the octree's
// cells at one level, so each non-empty leaf is one cell holding one point (thesis section 3.2).
// A centred cube would cut every grid cell and push the tree to the depth limit.
//
// A low corner whose float spacing is already the unit is a multiple of it whatever the scene
// looks like: a mesh at 1.5e4, where floats are 2^-10 apart, would be taken for a grid-aligned
// scene at depth 7 and get a cube of side 0.25 instead of 0.156. So the corner must be a multiple
// of a unit at least 2^8 times its own float spacing (in the world, where the coordinates were
// rounded; `origin` is the tree's), which no scene is by chance, and which the thesis's integer
// corners are at every depth it uses.
namespace {

bool anchored_root_cube(const DBox& all, const glm::vec3& origin, int max_depth, glm::vec3& centre,
                        float& half) {
  const glm::dvec3 ext = all.hi - all.lo;
  const double emax = std::max({ext.x, ext.y, ext.z});
  if (!(emax > 0.0)) return false;
  double side = std::ldexp(1.0, std::ilogb(emax));
  if (side < emax) side *= 2.0;
  const double unit = std::ldexp(side, -(max_depth + 1));
  const double limit = std::ldexp(1.0, 24);
  for (int a = 0; a < 3; ++a) {
    const double k = all.lo[a] / unit;
    if (k != std::nearbyint(k) || (std::fabs(all.lo[a]) + side) / unit >= limit) return false;
    const double world_lo = all.lo[a] + static_cast<double>(origin[a]);
    if (world_lo != 0.0 && unit < std::ldexp(1.0, std::ilogb(world_lo) - 23 + 8)) return false;
  }
  centre = glm::vec3(static_cast<float>(all.lo.x + 0.5 * side),
                     static_cast<float>(all.lo.y + 0.5 * side),
                     static_cast<float>(all.lo.z + 0.5 * side));
  half = static_cast<float>(0.5 * side);
  return true;
}

void require_finite(const DBox& all) {
  for (int a = 0; a < 3; ++a)
    if (!std::isfinite(all.lo[a]) || !std::isfinite(all.hi[a]))
      throw Error(
          "octree build: the scene has a non-finite coordinate (Scene::validate rejects it)");
}

}  // namespace

// The tree's origin. Float cells cannot be finer than the float spacing where they lie: at 1e4
// that is 2^-10, and the dyadic grid below then forces the root cube of a 0.15-sized mesh to
// depth 7 up to 128 of those units (0.125 instead of 0.078), with the cells 1.6 times too wide,
// and beyond 1.6e4 a depth-7 cell would be narrower than one float step. Cells relative to an
// origin near the scene are as fine as in place, at any distance.
//
// An axis keeps origin 0 while the scene's centre lies within four half-extents of the world
// origin on it: there the relative and the world frame differ little, and every such scene (the
// built-in ones, the thesis's cloud on its integer grid) keeps its tree bit for bit. Otherwise the
// origin is the centre rounded to a multiple of the largest power of two not above the
// half-extent, then to float. Then every coordinate x of the scene on that axis lies between
// half and twice the origin o (it is within a half-extent of a centre more than four half-extents
// from zero), so x - o is exact in float (Sterbenz): the relative primitives the builder classifies
// are the scene's own, and a translation by a multiple of that power of two gives the same
// relative coordinates, hence the same tree. The check below keeps origin 0 should that ever fail.
glm::vec3 tree_origin(const DBox& all) {
  require_finite(all);
  const glm::dvec3 c = 0.5 * (all.lo + all.hi);
  const glm::dvec3 ext = all.hi - all.lo;
  const double half_extent = 0.5 * std::max({ext.x, ext.y, ext.z});
  glm::vec3 origin(0.0f);
  for (int a = 0; a < 3; ++a) {
    if (!(std::fabs(c[a]) > 4.0 * half_extent)) continue;
    const double step = half_extent > 0.0 ? std::ldexp(1.0, std::ilogb(half_extent)) : 0.0;
    const auto o = static_cast<float>(step > 0.0 ? std::nearbyint(c[a] / step) * step : c[a]);
    const double od = static_cast<double>(o);
    const bool sterbenz = od > 0.0 ? (all.lo[a] >= 0.5 * od && all.hi[a] <= 2.0 * od)
                                   : (all.hi[a] <= 0.5 * od && all.lo[a] >= 2.0 * od);
    if (sterbenz) origin[a] = o;
  }
  return origin;
}

void root_cube(const DBox& all, const glm::vec3& origin, int max_depth, glm::vec3& centre,
               float& half) {
  require_finite(all);
  if (anchored_root_cube(all, origin, max_depth, centre, half)) return;
  const glm::dvec3 c = 0.5 * (all.lo + all.hi);
  const glm::dvec3 ext = all.hi - all.lo;
  const double cmax = std::max({std::fabs(c.x), std::fabs(c.y), std::fabs(c.z)});
  // The absolute floor keeps a scene that is a single point (or coincident primitives) from
  // getting a zero-sized cube.
  const double need =
      0.5 * std::max({ext.x, ext.y, ext.z}) * (1.0 + kRootRelativeMargin) + 1e-6 * (1.0 + cmax);
  const double cells = std::ldexp(1.0, max_depth);  // finest cells per half-side
  const double limit = std::ldexp(1.0, 24);         // integers below this are exact floats
  double u = std::ldexp(1.0, std::ilogb(cmax + need) - 24);
  for (;;) {
    glm::dvec3 grid_centre;
    double shift = 0.0, cmax_units = 0.0;
    for (int a = 0; a < 3; ++a) {
      grid_centre[a] = std::nearbyint(c[a] / u);
      shift = std::max(shift, std::fabs(grid_centre[a] * u - c[a]));
      cmax_units = std::max(cmax_units, std::fabs(grid_centre[a]));
    }
    // Half-size in units of u: enough to cover the bounds after the centre moved onto the grid,
    // and a multiple of 2^max_depth so that the finest half-size is a whole number of units.
    const double n = std::ceil(std::ceil((need + shift) / u) / cells) * cells;
    if (cmax_units + n < limit) {
      centre =
          glm::vec3(static_cast<float>(grid_centre.x * u), static_cast<float>(grid_centre.y * u),
                    static_cast<float>(grid_centre.z * u));
      half = static_cast<float>(n * u);
      break;
    }
    u *= 2.0;
  }
  for (int a = 0; a < 3; ++a) {
    // Both hold by construction (all values involved are exact floats); checked because the whole
    // build relies on them.
    const float lo = centre[a] - half, hi = centre[a] + half;
    if (!(static_cast<double>(lo) < all.lo[a] && static_cast<double>(hi) > all.hi[a]))
      throw Error("octree build: internal error placing the root cube");
  }
}

}  // namespace cells

using cells::to_d;

glm::vec3 octree_child_centre(const glm::vec3& centre, float half, int octant) {
  return cells::child_centre(centre, half, octant);
}

bool triangle_box_overlap(const glm::vec3& centre, float half, const glm::vec3& a,
                          const glm::vec3& b, const glm::vec3& c) {
  return cells::triangle_cube(centre, half, a, b, c);
}

// Spheres are tested exactly and strictly (squared distance < r^2, no margin). A sphere that only
// touches a cube at one point need not be listed there: a ray reaching that point also touches the
// cube on the sphere's side of the tangent plane, which the sphere's interior reaches and which
// therefore lists it, and the kernel's widened box test visits every cube a ray touches. This is
// what lets the thesis's cloud (radius 0.5 in unit cells, touching its neighbours' faces) end in
// leaves of exactly one cell, as its section 3.2 says, instead of splitting to the depth limit.
bool sphere_box_overlap(const glm::vec3& centre, float half, const glm::vec3& sc, float r) {
  return cells::sphere_cube(centre, half, sc, r);
}

}  // namespace octrace
