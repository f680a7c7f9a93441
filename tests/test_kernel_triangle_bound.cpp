// The watertight triangle test's t error bound (core/kernel/geom/triangle.h) must not depend on the
// units of the scene or on the length of the ray's direction: scaling by a power of two is exact
// in float, so the kernel's answer must scale exactly with it. It once did not (numerics.md case
// 19): the bound mixed a length with a t, and shadow rays 3e-5 long in a scene scaled by 1e-4
// refused their occluders. Host tests of the kernel's own function, on rays where the bound
// decides.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "octrace/host_kernel.h"

namespace octrace {
namespace {

struct BoundRay {
  OctVec3 org, dir, p0, p1, p2;
};

OctVec3 v3(double x, double y, double z) {
  return vec3_make(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z));
}

// Rays for which the error bound is what decides: rays leaving a random triangle from points on it
// (as a secondary ray with `--offset none` does), from either side, in every direction, and rays
// from a point on a plane towards a second triangle close beside it, the case-19 shadow ray from
// the ceiling past the lamp panel, with directions of every length from 1e-3 to 1e2.
std::vector<BoundRay> bound_rays() {
  std::mt19937 rng(19);
  std::uniform_real_distribution<double> u(-1.0, 1.0), w(0.0, 1.0);
  std::vector<BoundRay> rays;
  for (int i = 0; i < 4000; ++i) {
    BoundRay r;
    r.p0 = v3(u(rng), u(rng), u(rng));
    r.p1 = v3(u(rng), u(rng), u(rng));
    r.p2 = v3(u(rng), u(rng), u(rng));
    double b1 = w(rng), b2 = w(rng);
    if (b1 + b2 > 1.0) b1 = 1.0 - b1, b2 = 1.0 - b2;
    const OctVec3 q = vec3_add(vec3_add(vec3_scale(r.p0, static_cast<float>(1.0 - b1 - b2)),
                                        vec3_scale(r.p1, static_cast<float>(b1))),
                               vec3_scale(r.p2, static_cast<float>(b2)));
    const double len = std::pow(10.0, -3.0 + 5.0 * w(rng));
    if (i % 2 == 0) {
      r.org = q;
      r.dir = vec3_scale(vec3_normalize(v3(u(rng), u(rng), u(rng))), static_cast<float>(len));
    } else {
      // Case 19's shadow ray: from a ceiling point 0.02 above a lamp panel's corner, past the
      // panel's edge, towards a light 0.15 below the ceiling; some rays cross the panel, some not.
      r.p0 = v3(-0.25, 0.0, -0.25);
      r.p1 = v3(0.25 + 0.01 * u(rng), 0.0, -0.25);
      r.p2 = v3(0.25, 0.0, 0.25 + 0.01 * u(rng));
      r.org = v3(0.2 + 0.1 * w(rng), 0.02, 0.2 * u(rng));
      const OctVec3 to = v3(0.0, -0.15, 0.1);
      r.dir = vec3_scale(vec3_sub(to, r.org), static_cast<float>(len));
    }
    rays.push_back(r);
  }
  return rays;
}

float hit_t(const BoundRay& r, float dir_scale, float scene_scale) {
  const OctRayState ray = ray_setup(vec3_scale(r.org, scene_scale),
                                    vec3_scale(r.dir, dir_scale * scene_scale), 0.0f, OCT_INFINITY);
  return triangle_intersect(&ray, vec3_scale(r.p0, scene_scale), vec3_scale(r.p1, scene_scale),
                            vec3_scale(r.p2, scene_scale));
}

// With the direction scaled by 2^k, t scales by 2^-k exactly and every hit or miss stays; with the
// scene and the direction scaled alike (a shadow ray in a scene drawn in other units), t stays.
TEST(TriangleErrorBound, ScalesExactlyWithTheDirectionAndTheScene) {
  const std::vector<BoundRay> rays = bound_rays();
  std::size_t hits = 0, refused = 0;
  for (const BoundRay& r : rays) {
    const OctRayState ray = ray_setup(r.org, r.dir, 0.0f, OCT_INFINITY);
    float u, v, w, ts, err;
    if (triangle_edges(&ray, r.p0, r.p1, r.p2, &u, &v, &w, &ts, &err) && u + v + w != 0.0f) {
      const float t = ts / (u + v + w);
      refused += t > 0.0f && t <= err / std::fabs(u + v + w);
    }
    hits += hit_t(r, 1.0f, 1.0f) >= 0.0f;
  }
  std::printf("%zu rays: %zu hits, %zu refused by the t error bound\n", rays.size(), hits, refused);
  RecordProperty("refused_by_bound", static_cast<int>(refused));
  // Without rays the bound refuses, the test could not see a bound that scales wrongly.
  EXPECT_GT(refused, 100u);
  EXPECT_GT(hits, 100u);
  for (const int k : {-20, -12, -6, 6, 12, 20}) {
    const float s = std::ldexp(1.0f, k);
    std::size_t dir_differ = 0, scene_differ = 0;
    for (const BoundRay& r : rays) {
      const float t0 = hit_t(r, 1.0f, 1.0f);
      const float td = hit_t(r, s, 1.0f);
      dir_differ += t0 < 0.0f ? td >= 0.0f : td != t0 / s;
      // Scene scales stay within 2^-16 to 2^16 so that no product of coordinates nears the
      // denormals.
      if (std::abs(k) <= 12) scene_differ += hit_t(r, 1.0f, s) != t0;
    }
    EXPECT_EQ(dir_differ, 0u) << "direction scaled by 2^" << k << ", of " << rays.size();
    EXPECT_EQ(scene_differ, 0u) << "scene and direction scaled by 2^" << k;
  }
}

}  // namespace
}  // namespace octrace
