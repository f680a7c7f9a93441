// The reference tracer deliberately shares no code with core/kernel: different algorithms
// (Moller-Trumbore, the textbook quadratic), double precision, no acceleration structure. When
// it and the kernel agree, the agreement means something.
#include "octrace/reference.h"

#include <algorithm>
#include <cmath>

namespace octrace {

namespace {

struct D3 {
  double x, y, z;
};
D3 sub(D3 a, D3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
double dot(D3 a, D3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
D3 cross(D3 a, D3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
D3 d3(const glm::vec3& v) { return {v.x, v.y, v.z}; }

struct RayD {
  D3 o, d;
  double tmin, tmax;
};

RayD ray_d(const OctRay& r) {
  return {{r.org_tmin.x, r.org_tmin.y, r.org_tmin.z},
          {r.dir_tmax.x, r.dir_tmax.y, r.dir_tmax.z},
          r.org_tmin.w,
          r.dir_tmax.w};
}

RayD ray_d(const RefRay& r) {
  return {{r.org.x, r.org.y, r.org.z}, {r.dir.x, r.dir.y, r.dir.z}, r.tmin, r.tmax};
}

bool ray_ok(const RayD& r) {
  const double s = r.o.x + r.o.y + r.o.z + r.d.x + r.d.y + r.d.z + r.tmin;
  if (!std::isfinite(s) || std::isnan(r.tmax) || !(r.tmin <= r.tmax)) return false;
  return !(r.d.x == 0.0 && r.d.y == 0.0 && r.d.z == 0.0);
}

// Moller-Trumbore; margin widens (positive) or shrinks (negative) the triangle in barycentric
// terms. Zero-area triangles are never hit.
double tri_hit(const RayD& r, D3 a, D3 b, D3 c, double margin) {
  const D3 e1 = sub(b, a), e2 = sub(c, a);
  const D3 p = cross(r.d, e2);
  const double det = dot(e1, p);
  const D3 n = cross(e1, e2);
  if (dot(n, n) == 0.0 || det == 0.0) return INFINITY;
  const double inv = 1.0 / det;
  const D3 s = sub(r.o, a);
  const double u = dot(s, p) * inv;
  const D3 q = cross(s, e1);
  const double v = dot(r.d, q) * inv;
  if (u < -margin || v < -margin || u + v > 1.0 + margin) return INFINITY;
  const double t = dot(e2, q) * inv;
  return (t > r.tmin && t < r.tmax) ? t : INFINITY;
}

double sphere_hit(const RayD& r, D3 c, double radius, double margin) {
  const double rr = radius * (1.0 + margin);
  const D3 f = sub(r.o, c);
  const double a = dot(r.d, r.d);
  const double b = dot(f, r.d);
  const double cc = dot(f, f) - rr * rr;
  const double disc = b * b - a * cc;
  if (disc < 0.0) return INFINITY;
  const double sq = std::sqrt(disc);
  const double t0 = (-b - sq) / a, t1 = (-b + sq) / a;
  if (t0 > r.tmin && t0 < r.tmax) return t0;
  if (t1 > r.tmin && t1 < r.tmax) return t1;
  return INFINITY;
}

}  // namespace

ReferenceTracer::ReferenceTracer(const Scene& scene) : scene_(scene) {}

namespace {

double prim_hit_d(const Scene& scene, const RayD& r, std::int32_t prim, double margin) {
  if (!ray_ok(r) || prim < 0) return INFINITY;
  const auto nt = static_cast<std::int32_t>(scene.triangles.size());
  if (prim < nt) {
    const Triangle& t = scene.triangles[prim];
    return tri_hit(r, d3(scene.vertices[t.v[0]]), d3(scene.vertices[t.v[1]]),
                   d3(scene.vertices[t.v[2]]), margin);
  }
  const std::size_t si = static_cast<std::size_t>(prim - nt);
  if (si >= scene.spheres.size()) return INFINITY;
  const Sphere& s = scene.spheres[si];
  return sphere_hit(r, d3(s.centre), s.radius, margin);
}

RefHit closest_d(const Scene& scene, const RayD& r, double margin) {
  RefHit best;
  const auto n = static_cast<std::int32_t>(scene.prim_count());
  if (!ray_ok(r)) return best;
  for (std::int32_t i = 0; i < n; ++i) {
    const double t = prim_hit_d(scene, r, i, margin);
    if (t < best.t) {
      best.t = t;
      best.prim = i;
    }
  }
  return best;
}

}  // namespace

double ReferenceTracer::prim_hit(const OctRay& ray, std::int32_t prim, double margin) const {
  return prim_hit_d(scene_, ray_d(ray), prim, margin);
}

double ReferenceTracer::prim_hit(const RefRay& ray, std::int32_t prim, double margin) const {
  return prim_hit_d(scene_, ray_d(ray), prim, margin);
}

RefHit ReferenceTracer::closest(const OctRay& ray, double margin) const {
  return closest_d(scene_, ray_d(ray), margin);
}

RefHit ReferenceTracer::closest(const RefRay& ray, double margin) const {
  return closest_d(scene_, ray_d(ray), margin);
}

std::int32_t ReferenceTracer::any_hit(const RefRay& ray) const {
  const RayD r = ray_d(ray);
  if (!ray_ok(r)) return -1;
  const auto n = static_cast<std::int32_t>(scene_.prim_count());
  for (std::int32_t i = 0; i < n; ++i)
    if (std::isfinite(prim_hit_d(scene_, r, i, 0.0))) return i;
  return -1;
}

HitVerdict judge_hit(const ReferenceTracer& ref, const OctRay& ray, const OctHit& hit,
                     const HitTolerance& tol) {
  return judge_hit(ref, ray, hit, ref.closest(ray, 0.0), tol);
}

HitVerdict judge_hit(const ReferenceTracer& ref, const OctRay& ray, const OctHit& hit,
                     const RefHit& exact, const HitTolerance& tol) {
  // Relative in t, plus an absolute floor for hits close to the origin: a float origin is only
  // known to about 2^-23 of its magnitude, which bounds how well any float kernel can place t.
  const RayD rd = ray_d(ray);
  const double dlen = std::sqrt(dot(rd.d, rd.d));
  const double omax = std::max({std::fabs(rd.o.x), std::fabs(rd.o.y), std::fabs(rd.o.z)});
  const double t_floor = dlen > 0.0 ? 8.0 * 1.2e-7 * omax / dlen : 0.0;
  const auto t_close = [&](double a, double b) {
    return std::fabs(a - b) <= tol.t_rel * std::fabs(b) + t_floor;
  };
  if (hit.prim == exact.prim && (hit.prim < 0 || t_close(hit.t, exact.t))) return HitVerdict::Match;
  // Something else: acceptable only where the reference cannot separate the answers either.
  const RefHit robust = ref.closest(ray, -tol.margin);
  if (hit.prim < 0) return robust.prim < 0 ? HitVerdict::Tie : HitVerdict::Mismatch;
  const double tk = ref.prim_hit(ray, hit.prim, tol.margin);
  if (!std::isfinite(tk) || !t_close(hit.t, tk)) return HitVerdict::Mismatch;
  if (robust.prim >= 0 && robust.t < static_cast<double>(hit.t) * (1.0 - tol.t_rel))
    return HitVerdict::Mismatch;
  return HitVerdict::Tie;
}

}  // namespace octrace
