// The order in which prepare_run puts a scene's triangles into their slots (the tri_vertices
// buffer, core/kernel/base/buffer_list.h): the Morton order of their centroids, so that the
// triangles of one leaf lie close together and a walk's first corner load in a leaf is rarely a
// cache miss on its own. The primitive ids that hits report do not change.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "octrace/scene.h"

namespace octrace {

// Entry s: the triangle for slot s. Triangles sorted by the 30-bit Morton code of their centroid
// on a 1024^3 grid over the centroids' bounds, equal codes by id; a scene of fewer than two
// triangles, or with a NaN centroid, gets the id order.
std::vector<std::uint32_t> morton_triangle_slots(const Scene& scene);

// Throws Error naming the scene unless `slots` is empty or a permutation of its triangles.
void check_triangle_slots(const Scene& scene, std::span<const std::uint32_t> slots);

}  // namespace octrace
