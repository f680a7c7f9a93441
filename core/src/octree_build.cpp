// The canonical octree builder (thesis section 3.3.1): a bounding cube around the scene, split
// into eight while a node holds more than max_prims_per_leaf primitives and lies above max_depth,
// every primitive going to every child it overlaps.
//
// Conservativeness is the invariant everything else rests on: the kernel tests rays against the
// float cubes stored in the nodes, and a primitive the ray can reach inside a cell must be listed
// by that cell, or the traversal misses it. Two measures keep it. The root cube sits on a dyadic
// grid (root_cube) so that every node's float cube is exact and the cells tile without cracks.
// And the overlap tests run in double against the node's cube enlarged by a small relative
// margin, which puts any remaining rounding (in the kernel's primitive tests, in the tests here)
// on the side of listing a primitive once too often, never once too few.

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <exception>
#include <mutex>
#include <thread>
#include <utility>

#include "octrace/error.h"
#include "octrace/octree.h"

// The kernel's own Morton rule (and its depth limit), so that host and device keys cannot drift
// apart.
#include "octrace/host_kernel.h"

namespace octrace {

namespace {

// The root cube is the bounds' cube grown by this relative amount, so that primitives on the
// scene's boundary lie strictly inside it and no ray test at the root ever grazes them.
constexpr double kRootRelativeMargin = 1e-4;

// Overlap tests use the node's cube grown by this fraction of (half + |centre|), some sixteen
// times the float rounding of a coordinate of that size (6e-8 relative). The cubes themselves are
// exact; the margin absorbs rounding in the kernel's ray-primitive tests, whose hit points may lie
// a few ulps off the primitive, and keeps this file correct should a cube ever not be exact.
constexpr double kOverlapRelativeMargin = 1e-6;

// Below this many primitives the build runs on one thread: starting threads costs more than a
// small tree takes to build.
constexpr std::size_t kParallelMinPrims = 20000;

struct DBox {
  glm::dvec3 lo{0.0};
  glm::dvec3 hi{0.0};
};

glm::dvec3 to_d(const glm::vec3& v) { return glm::dvec3(v.x, v.y, v.z); }

double max_abs(const glm::vec3& v) {
  return std::max({std::fabs(static_cast<double>(v.x)), std::fabs(static_cast<double>(v.y)),
                   std::fabs(static_cast<double>(v.z))});
}

// The cube a conservative test uses: the float cube, in double, grown by the margin above.
double enlarged_half(const glm::vec3& centre, float half) {
  const double h = static_cast<double>(half);
  return h + kOverlapRelativeMargin * (h + max_abs(centre));
}

// Separating-axis test (Akenine-Moller 2001) of a triangle against a cube at the origin with
// half-size h: the three box normals, the nine cross products of box axes and triangle edges, and
// the triangle's plane. Written with general cross products instead of the unrolled original;
// the axes and the projections are the same. A degenerate triangle keeps the axes that are
// non-zero, so a segment or a point is tested as such and never rejected wrongly.
bool sat_triangle_cube(const glm::dvec3& v0, const glm::dvec3& v1, const glm::dvec3& v2, double h) {
  for (int a = 0; a < 3; ++a) {
    const double lo = std::min({v0[a], v1[a], v2[a]});
    const double hi = std::max({v0[a], v1[a], v2[a]});
    if (lo > h || hi < -h) return false;
  }
  const glm::dvec3 edges[3] = {v1 - v0, v2 - v1, v0 - v2};
  for (int a = 0; a < 3; ++a) {
    glm::dvec3 unit(0.0);
    unit[a] = 1.0;
    for (const glm::dvec3& e : edges) {
      const glm::dvec3 axis = glm::cross(unit, e);
      const double p0 = glm::dot(axis, v0), p1 = glm::dot(axis, v1), p2 = glm::dot(axis, v2);
      const double r = h * (std::fabs(axis.x) + std::fabs(axis.y) + std::fabs(axis.z));
      if (std::min({p0, p1, p2}) > r || std::max({p0, p1, p2}) < -r) return false;
    }
  }
  const glm::dvec3 n = glm::cross(edges[0], edges[1]);
  const double r = h * (std::fabs(n.x) + std::fabs(n.y) + std::fabs(n.z));
  return std::fabs(glm::dot(n, v0)) <= r;
}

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

// A node while the tree is being built. Subtrees are built into flat per-task arrays (no
// allocation per node, which dominated the build time) with the eight children of a node
// contiguous, and flattened into CanonicalOctree::nodes at the end, so that the final order
// (breadth first) does not depend on which thread built which subtree.
struct BuildNode {
  glm::vec3 centre{0.0f};
  float half = 0.0f;
  int level = 0;
  std::uint32_t key = 1;
  std::int32_t kind = OCT_NODE_EMPTY_LEAF;
  std::int32_t first_child = -1;  // internal nodes: index of child 0 in the same BuildTree
  std::int32_t subtree = -1;      // top tree only: the task tree that continues this node
  std::uint32_t first_prim = 0;   // leaves: range in BuildTree::prims
  std::uint32_t prim_count = 0;
};

struct BuildTree {
  std::vector<BuildNode> nodes;
  std::vector<std::uint32_t> prims;
};

using PrimList = std::vector<std::uint32_t>;
using ChildLists = std::array<PrimList, 8>;
// Child lists per level, reused across the nodes one thread builds.
using Scratch = std::vector<ChildLists>;

class Builder {
 public:
  Builder(const Scene& scene, const OctreeParams& params) : scene_(scene), params_(params) {
    const std::size_t tris = scene.triangles.size();
    boxes_.resize(scene.prim_count());
    for (std::size_t i = 0; i < tris; ++i) {
      const Triangle& t = scene.triangles[i];
      DBox b{glm::dvec3(INFINITY), glm::dvec3(-INFINITY)};
      for (std::uint32_t v : t.v) {
        const glm::dvec3 p = to_d(scene.vertices.at(v));
        b.lo = glm::min(b.lo, p);
        b.hi = glm::max(b.hi, p);
      }
      boxes_[i] = b;
    }
    for (std::size_t i = 0; i < scene.spheres.size(); ++i) {
      const Sphere& s = scene.spheres[i];
      const glm::dvec3 c = to_d(s.centre);
      const double r = std::fabs(static_cast<double>(s.radius));
      boxes_[tris + i] = DBox{c - r, c + r};
    }
  }

  const std::vector<DBox>& boxes() const { return boxes_; }

  // Decides what node `index` of `tree`, holding `prims`, becomes. A leaf copies its list into
  // the tree; an internal node gets its eight children appended to the tree, and `lists` holds
  // their primitives. Returns true for an internal node.
  bool split(BuildTree& tree, std::int32_t index, const PrimList& prims, ChildLists& lists) const {
    const BuildNode node = tree.nodes[static_cast<std::size_t>(index)];
    if (prims.empty()) {
      tree.nodes[static_cast<std::size_t>(index)].kind = OCT_NODE_EMPTY_LEAF;
      return false;
    }
    if (prims.size() <= static_cast<std::size_t>(params_.max_prims_per_leaf) ||
        node.level >= params_.max_depth) {
      make_leaf(tree, index, prims);
      return false;
    }
    glm::vec3 centres[8];
    for (int o = 0; o < 8; ++o) centres[o] = octree_child_centre(node.centre, node.half, o);
    const float child_half = node.half * 0.5f;
    // Siblings on the same side of an axis share that axis's float interval (octree_child_centre
    // computes it the same way for each), so one interval per side and axis describes all eight
    // enlarged children.
    double side_lo[3][2], side_hi[3][2];
    for (int a = 0; a < 3; ++a) {
      for (int s = 0; s < 2; ++s) {
        const glm::vec3& c = centres[s << a];
        const double h = enlarged_half(c, child_half);
        side_lo[a][s] = static_cast<double>(c[a]) - h;
        side_hi[a][s] = static_cast<double>(c[a]) + h;
      }
    }
    for (auto& l : lists) l.clear();
    for (std::uint32_t id : prims) {
      const DBox& b = boxes_[id];
      int sides[3];  // bit s set: the primitive's box reaches side s of this axis
      for (int a = 0; a < 3; ++a) {
        sides[a] = (b.lo[a] <= side_hi[a][0] && b.hi[a] >= side_lo[a][0] ? 1 : 0) |
                   (b.lo[a] <= side_hi[a][1] && b.hi[a] >= side_lo[a][1] ? 2 : 0);
      }
      int candidates[8], n = 0;
      for (int o = 0; o < 8; ++o)
        if ((sides[0] >> (o & 1) & 1) && (sides[1] >> (o >> 1 & 1) & 1) &&
            (sides[2] >> (o >> 2 & 1) & 1))
          candidates[n++] = o;
      // A box that reaches one child only needs no exact test: whatever part of the primitive
      // lies in the parent lies in that child. Listing it is conservative either way.
      if (n == 1) {
        lists[candidates[0]].push_back(id);
        continue;
      }
      for (int i = 0; i < n; ++i) {
        const int o = candidates[i];
        if (overlaps(id, centres[o], child_half)) lists[o].push_back(id);
      }
    }
    // A split is futile when every child that receives primitives receives all of them and at
    // least two do: coincident or overlapping primitives that straddle a plane stay together at
    // every depth, and splitting them further would only copy the same list into ever more cells
    // (1000 identical triangles would fill every cell along their surface down to max_depth).
    // Such a node becomes a leaf with more than max_prims_per_leaf primitives. One non-empty
    // child holding everything is not futile: a tight cluster descends into a smaller cube until
    // it separates, and the depth cap bounds that chain.
    int non_empty = 0;
    bool all_full = true;
    for (const auto& l : lists) {
      if (l.empty()) continue;
      ++non_empty;
      if (l.size() != prims.size()) all_full = false;
    }
    if (non_empty >= 2 && all_full) {
      make_leaf(tree, index, prims);
      return false;
    }
    const auto first = static_cast<std::int32_t>(tree.nodes.size());
    tree.nodes[static_cast<std::size_t>(index)].kind = OCT_NODE_INTERNAL;
    tree.nodes[static_cast<std::size_t>(index)].first_child = first;
    for (int o = 0; o < 8; ++o) {
      BuildNode child;
      child.centre = centres[o];
      child.half = child_half;
      child.level = node.level + 1;
      child.key = morton_child_key(node.key, static_cast<std::uint32_t>(o));
      tree.nodes.push_back(child);
    }
    return true;
  }

  // Builds the whole subtree below node `index` on the calling thread, depth first.
  void build(BuildTree& tree, std::int32_t index, const PrimList& prims, Scratch& scratch) const {
    const int level = tree.nodes[static_cast<std::size_t>(index)].level;
    ChildLists& lists = scratch[static_cast<std::size_t>(level)];
    if (!split(tree, index, prims, lists)) return;
    const std::int32_t first = tree.nodes[static_cast<std::size_t>(index)].first_child;
    // The children's lists live in this level's scratch, which deeper levels do not touch.
    for (int o = 0; o < 8; ++o) build(tree, first + o, lists[o], scratch);
  }

  Scratch make_scratch() const { return Scratch(static_cast<std::size_t>(params_.max_depth) + 1); }

 private:
  bool overlaps(std::uint32_t id, const glm::vec3& centre, float half) const {
    const std::size_t tris = scene_.triangles.size();
    if (id < tris) {
      const Triangle& t = scene_.triangles[id];
      return triangle_box_overlap(centre, half, scene_.vertices[t.v[0]], scene_.vertices[t.v[1]],
                                  scene_.vertices[t.v[2]]);
    }
    const Sphere& s = scene_.spheres[id - tris];
    return sphere_box_overlap(centre, half, s.centre, s.radius);
  }

  static void make_leaf(BuildTree& tree, std::int32_t index, const PrimList& prims) {
    BuildNode& n = tree.nodes[static_cast<std::size_t>(index)];
    n.kind = OCT_NODE_LEAF;
    n.first_prim = static_cast<std::uint32_t>(tree.prims.size());
    n.prim_count = static_cast<std::uint32_t>(prims.size());
    tree.prims.insert(tree.prims.end(), prims.begin(), prims.end());
  }

  const Scene& scene_;
  const OctreeParams& params_;
  std::vector<DBox> boxes_;
};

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
// relative 2^-13 at depth 10 for a scene around the origin, more for a scene far from it, where
// float could not resolve finer cells anyway.
// The cube for a grid-aligned scene, when it exists: anchored at the bounds' low corner, with the
// smallest power-of-two side that covers them, and exact in float down to max_depth (the low
// corner a multiple of the finest half-size, every coordinate below 2^24 of those units). The
// thesis's cloud (integer bounds, unit cells) then has the scene's own grid cells as the octree's
// cells at one level, so each non-empty leaf is one cell holding one point (thesis section 3.2).
// A centred cube would cut every grid cell and push the tree to the depth limit.
bool anchored_root_cube(const DBox& all, int max_depth, glm::vec3& centre, float& half) {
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
  }
  centre = glm::vec3(static_cast<float>(all.lo.x + 0.5 * side),
                     static_cast<float>(all.lo.y + 0.5 * side),
                     static_cast<float>(all.lo.z + 0.5 * side));
  half = static_cast<float>(0.5 * side);
  return true;
}

void root_cube(const std::vector<DBox>& boxes, int max_depth, glm::vec3& centre, float& half) {
  DBox all{glm::dvec3(INFINITY), glm::dvec3(-INFINITY)};
  for (const DBox& b : boxes) {
    all.lo = glm::min(all.lo, b.lo);
    all.hi = glm::max(all.hi, b.hi);
  }
  for (int a = 0; a < 3; ++a)
    if (!std::isfinite(all.lo[a]) || !std::isfinite(all.hi[a]))
      throw Error(
          "octree build: the scene has a non-finite coordinate (Scene::validate rejects it)");
  if (anchored_root_cube(all, max_depth, centre, half)) return;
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

// Builds the top levels on the calling thread, then the subtrees below them on all hardware
// threads, each into a task tree of its own that the top tree's node points at (subtree). Each
// subtree depends only on its node and primitives, so the result is the same whatever the
// scheduling.
void build_parallel(const Builder& builder, BuildTree& top, std::vector<BuildTree>& tasks,
                    PrimList prims) {
  struct Pending {
    std::int32_t index;
    PrimList prims;
  };
  std::vector<Pending> frontier;
  frontier.push_back(Pending{0, std::move(prims)});
  // Two levels give up to 64 subtrees, enough to balance uneven ones over a few cores.
  for (int round = 0; round < 2; ++round) {
    std::vector<Pending> next;
    for (Pending& p : frontier) {
      ChildLists lists;
      if (!builder.split(top, p.index, p.prims, lists)) continue;
      const std::int32_t first = top.nodes[static_cast<std::size_t>(p.index)].first_child;
      for (int o = 0; o < 8; ++o) next.push_back(Pending{first + o, std::move(lists[o])});
    }
    frontier = std::move(next);
  }
  tasks.resize(frontier.size());
  for (std::size_t i = 0; i < frontier.size(); ++i) {
    top.nodes[static_cast<std::size_t>(frontier[i].index)].subtree = static_cast<std::int32_t>(i);
    tasks[i].nodes.push_back(top.nodes[static_cast<std::size_t>(frontier[i].index)]);
    tasks[i].nodes[0].subtree = -1;
  }
  const unsigned threads =
      std::min<unsigned>(std::max(1u, std::thread::hardware_concurrency()),
                         static_cast<unsigned>(std::max<std::size_t>(1, frontier.size())));
  std::atomic<std::size_t> next_task{0};
  std::exception_ptr failure;
  std::mutex failure_mutex;
  auto worker = [&] {
    Scratch scratch = builder.make_scratch();
    for (;;) {
      const std::size_t i = next_task.fetch_add(1);
      if (i >= frontier.size()) return;
      try {
        builder.build(tasks[i], 0, frontier[i].prims, scratch);
        PrimList().swap(frontier[i].prims);
      } catch (...) {
        std::lock_guard<std::mutex> lock(failure_mutex);
        if (!failure) failure = std::current_exception();
      }
    }
  };
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
}

// Breadth-first flattening: parents before children, the eight children of a node contiguous and
// in octant order, leaf lists concatenated in node order.
void flatten(const BuildTree& top, const std::vector<BuildTree>& tasks, CanonicalOctree& tree) {
  struct Ref {
    const BuildTree* tree;
    std::int32_t index;
  };
  auto resolve = [&](Ref r) {
    const BuildNode& n = r.tree->nodes[static_cast<std::size_t>(r.index)];
    return n.subtree >= 0 ? Ref{&tasks[static_cast<std::size_t>(n.subtree)], 0} : r;
  };
  std::size_t total_nodes = top.nodes.size(), total_prims = top.prims.size();
  for (const BuildTree& t : tasks) {
    total_nodes += t.nodes.size();
    total_prims += t.prims.size();
  }
  std::vector<Ref> order;
  order.reserve(total_nodes);
  order.push_back(resolve(Ref{&top, 0}));
  tree.nodes.clear();
  tree.nodes.reserve(total_nodes);
  tree.leaf_prims.clear();
  tree.leaf_prims.reserve(total_prims);
  for (std::size_t i = 0; i < order.size(); ++i) {
    const Ref r = order[i];
    const BuildNode& b = r.tree->nodes[static_cast<std::size_t>(r.index)];
    OctreeNode n;
    n.centre = b.centre;
    n.half = b.half;
    n.kind = b.kind;
    n.level = b.level;
    n.key = b.key;
    tree.depth = std::max(tree.depth, b.level);
    if (b.kind == OCT_NODE_INTERNAL) {
      ++tree.internal;
      for (int o = 0; o < 8; ++o) {
        n.children[o] = static_cast<std::int32_t>(order.size());
        order.push_back(resolve(Ref{r.tree, b.first_child + o}));
      }
    } else if (b.kind == OCT_NODE_LEAF) {
      ++tree.leaves;
      n.first_prim = static_cast<std::uint32_t>(tree.leaf_prims.size());
      n.prim_count = b.prim_count;
      const auto src = r.tree->prims.begin() + b.first_prim;
      tree.leaf_prims.insert(tree.leaf_prims.end(), src, src + b.prim_count);
      tree.max_leaf_prims = std::max(tree.max_leaf_prims, n.prim_count);
    } else {
      ++tree.empty_leaves;
    }
    tree.nodes.push_back(n);
  }
}

}  // namespace

void validate_octree_params(const OctreeParams& p) {
  if (p.max_depth < 0 || p.max_depth > OCT_MORTON_MAX_DEPTH)
    throw OptionError("--max-depth",
                      fmt::format("{} is outside 0..{} (the 32-bit Morton key holds {} levels)",
                                  p.max_depth, OCT_MORTON_MAX_DEPTH, OCT_MORTON_MAX_DEPTH));
  if (p.max_prims_per_leaf < 1)
    throw OptionError("--max-prims-per-leaf", fmt::format("{} is below 1", p.max_prims_per_leaf));
}

glm::vec3 octree_child_centre(const glm::vec3& centre, float half, int octant) {
  const float q = half * 0.5f;
  return glm::vec3((octant & 1) ? centre.x + q : centre.x - q,
                   (octant & 2) ? centre.y + q : centre.y - q,
                   (octant & 4) ? centre.z + q : centre.z - q);
}

bool triangle_box_overlap(const glm::vec3& centre, float half, const glm::vec3& a,
                          const glm::vec3& b, const glm::vec3& c) {
  const glm::dvec3 bc = to_d(centre);
  return sat_triangle_cube(to_d(a) - bc, to_d(b) - bc, to_d(c) - bc, enlarged_half(centre, half));
}

// Spheres are tested exactly and strictly (squared distance < r^2, no margin). A sphere that only
// touches a cube at one point need not be listed there: a ray reaching that point also touches the
// cube on the sphere's side of the tangent plane, which the sphere's interior reaches and which
// therefore lists it, and the kernel's widened box test visits every cube a ray touches. This is
// what lets the thesis's cloud (radius 0.5 in unit cells, touching its neighbours' faces) end in
// leaves of exactly one cell, as its section 3.2 says, instead of splitting to the depth limit.
bool sphere_box_overlap(const glm::vec3& centre, float half, const glm::vec3& sc, float r) {
  return arvo_sphere_cube_strict(to_d(sc), std::fabs(static_cast<double>(r)), to_d(centre),
                                 static_cast<double>(half));
}

CanonicalOctree build_octree(const Scene& scene, const OctreeParams& params) {
  validate_octree_params(params);
  CanonicalOctree tree;
  tree.params = params;
  if (scene.prim_count() == 0) {
    // Nothing to hold: a single empty root around the origin keeps every layout well formed.
    tree.half = 1.0f;
    OctreeNode root;
    root.half = tree.half;
    tree.nodes.push_back(root);
    tree.empty_leaves = 1;
    return tree;
  }
  const Builder builder(scene, params);
  root_cube(builder.boxes(), params.max_depth, tree.centre, tree.half);

  BuildTree top;
  BuildNode root;
  root.centre = tree.centre;
  root.half = tree.half;
  top.nodes.push_back(root);
  std::vector<BuildTree> tasks;
  PrimList all(scene.prim_count());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<std::uint32_t>(i);
  if (all.size() >= kParallelMinPrims && std::thread::hardware_concurrency() > 1) {
    build_parallel(builder, top, tasks, std::move(all));
  } else {
    Scratch scratch = builder.make_scratch();
    builder.build(top, 0, all, scratch);
  }
  flatten(top, tasks, tree);
  return tree;
}

}  // namespace octrace
