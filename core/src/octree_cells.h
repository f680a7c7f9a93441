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
#pragma once

#include <glm/glm.hpp>

namespace octrace::cells {

struct DBox {
  glm::dvec3 lo{0.0};
  glm::dvec3 hi{0.0};
};

inline glm::dvec3 to_d(const glm::vec3& v) { return glm::dvec3(v.x, v.y, v.z); }

// The half-size of the cube the overlap tests use for a node: the float cube, in double, grown by
// the overlap margin.
double enlarged_half(const glm::vec3& centre, float half);

// Places the root cube around `all` (the bounds of every primitive): see octree_cells.cpp. Throws
// Error for non-finite bounds.
void root_cube(const DBox& all, int max_depth, glm::vec3& centre, float& half);

}  // namespace octrace::cells
