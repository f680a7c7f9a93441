#include "triangle_slots.h"

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "octrace/error.h"
#include "parallel_fill.h"

namespace octrace {

namespace {

// Bits 0..9 of v spread to bits 0, 3, ..., 27.
std::uint32_t spread_bits(std::uint32_t v) {
  v &= 0x3ffu;
  v = (v | (v << 16)) & 0x030000ffu;
  v = (v | (v << 8)) & 0x0300f00fu;
  v = (v | (v << 4)) & 0x030c30c3u;
  v = (v | (v << 2)) & 0x09249249u;
  return v;
}

struct CentroidBounds {
  glm::vec3 lo{INFINITY}, hi{-INFINITY};
  void add(const glm::vec3& c) {
    lo = glm::min(lo, c);
    hi = glm::max(hi, c);
  }
};

// Three times the centroid: the sort needs only the order, and the sum is exact in more cases.
glm::vec3 centroid3(const Scene& scene, std::size_t t) {
  const Triangle& tri = scene.triangles[t];
  return scene.vertices[tri.v[0]] + scene.vertices[tri.v[1]] + scene.vertices[tri.v[2]];
}

}  // namespace

std::vector<std::uint32_t> morton_triangle_slots(const Scene& scene) {
  const std::size_t n = scene.triangles.size();
  std::vector<std::uint32_t> slots(n);
  for_blocks(n, [&](std::size_t t) { slots[t] = static_cast<std::uint32_t>(t); });
  if (n < 2) return slots;
  const CentroidBounds box = tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, n, kFillGrain), CentroidBounds{},
      [&](const tbb::blocked_range<std::size_t>& r, CentroidBounds b) {
        for (std::size_t t = r.begin(); t != r.end(); ++t) b.add(centroid3(scene, t));
        return b;
      },
      [](CentroidBounds a, const CentroidBounds& b) {
        a.add(b.lo);
        a.add(b.hi);
        return a;
      });
  const glm::vec3 extent = box.hi - box.lo;
  if (!(std::isfinite(extent.x) && std::isfinite(extent.y) && std::isfinite(extent.z)))
    return slots;
  // A flat extent (a planar scene) maps every centroid to cell 0 on that axis.
  glm::vec3 scale(0.0f);
  for (int a = 0; a < 3; ++a)
    if (extent[a] > 0.0f && std::isfinite(1024.0f / extent[a])) scale[a] = 1024.0f / extent[a];
  // Key: Morton code above, triangle id below, so equal codes keep the id order.
  std::vector<std::uint64_t> keys(n), other(n);
  for_blocks(n, [&](std::size_t t) {
    const glm::vec3 q = (centroid3(scene, t) - box.lo) * scale;
    std::uint32_t code = 0;
    for (int a = 0; a < 3; ++a) {
      const float c = std::clamp(q[a], 0.0f, 1023.0f);
      code |= spread_bits(static_cast<std::uint32_t>(c)) << a;
    }
    keys[t] = (std::uint64_t{code} << 32) | t;
  });
  // Least significant digit first over the code's 30 bits, 10 at a time; each pass is stable.
  constexpr int kDigitBits = 10;
  constexpr std::size_t kBuckets = std::size_t{1} << kDigitBits;
  for (int shift = 32; shift < 62; shift += kDigitBits) {
    std::array<std::size_t, kBuckets> start{};
    for (const std::uint64_t k : keys) ++start[(k >> shift) & (kBuckets - 1)];
    std::size_t at = 0;
    for (std::size_t& s : start) {
      const std::size_t c = s;
      s = at;
      at += c;
    }
    for (const std::uint64_t k : keys) other[start[(k >> shift) & (kBuckets - 1)]++] = k;
    keys.swap(other);
  }
  for_blocks(n, [&](std::size_t s) { slots[s] = static_cast<std::uint32_t>(keys[s]); });
  return slots;
}

void check_triangle_slots(const Scene& scene, std::span<const std::uint32_t> slots) {
  if (slots.empty()) return;
  const std::size_t n = scene.triangles.size();
  bool permutation = slots.size() == n;
  std::vector<bool> seen(permutation ? n : 0, false);
  for (std::size_t s = 0; permutation && s < n; ++s) {
    permutation = slots[s] < n && !seen[slots[s]];
    if (permutation) seen[slots[s]] = true;
  }
  if (!permutation)
    throw Error(
        fmt::format("{}: the triangle slot order ({} entries) is not a permutation of "
                    "its {} triangles",
                    scene.source, slots.size(), n));
}

}  // namespace octrace
