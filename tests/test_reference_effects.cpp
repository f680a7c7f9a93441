// The physics of the double-precision reference's Whitted effects (reference_image.h,
// docs/shading.md): mirrors, Snell's law, Fresnel, total internal reflection, shadows, the ray
// counts and the path cut-offs, each checked against geometry or a textbook value rather than
// against another renderer. The image comparisons (image_io.h) that the conformance tests use
// on these images are checked at the end.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>

#include "octrace/error.h"
#include "octrace/image_io.h"
#include "octrace/prepared_scene.h"
#include "octrace/reference.h"
#include "octrace/reference_image.h"

namespace octrace {
namespace {

using glm::dvec3;
namespace rd = reference_detail;

constexpr double kPi = 3.14159265358979323846;

// Two triangles (a, b, c) and (a, c, d); the winding normal is (b - a) x (c - a).
void add_quad(Scene& s, glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 d, std::uint32_t mat) {
  const auto base = static_cast<std::uint32_t>(s.vertices.size());
  s.vertices.insert(s.vertices.end(), {a, b, c, d});
  s.triangles.push_back({{base, base + 1, base + 2}, mat});
  s.triangles.push_back({{base, base + 2, base + 3}, mat});
}

Material plain(const std::string& name, glm::vec3 ambient, glm::vec3 diffuse,
               glm::vec3 specular = glm::vec3(0.0f)) {
  Material m;
  m.name = name;
  m.ambient = ambient;
  m.diffuse = diffuse;
  m.specular = specular;
  return m;
}

Material mirror(float reflectivity, glm::vec3 ambient = glm::vec3(0.0f)) {
  Material m = plain("mirror", ambient, glm::vec3(0.0f));
  m.reflectivity = reflectivity;
  return m;
}

Material glass() {
  Material m = plain("glass", glm::vec3(0.0f), glm::vec3(0.0f));
  m.transparency = 1.0f;
  m.ior = 1.5f;
  return m;
}

OctLight light_at(glm::vec3 p, glm::vec3 c = glm::vec3(1.0f)) {
  return OctLight{float4{p.x, p.y, p.z, 0.0f}, float4{c.x, c.y, c.z, 0.0f}};
}

RefRay ray_towards(dvec3 from, dvec3 to) { return RefRay{from, to - from}; }

std::vector<const RefTracedRay*> of_kind(const std::vector<RefTracedRay>& log, RefRayKind k) {
  std::vector<const RefTracedRay*> out;
  for (const RefTracedRay& r : log)
    if (r.kind == k) out.push_back(&r);
  return out;
}

dvec3 hit_point(const RefTracedRay& r) { return r.ray.org + r.hit.t * r.ray.dir; }

double sin_between(dvec3 a, dvec3 b) {
  return glm::length(glm::cross(glm::normalize(a), glm::normalize(b)));
}

// --- Mirrors ---------------------------------------------------------------------------------

TEST(ReferenceEffects, MirrorPlaneShowsSphereAtMirroredPosition) {
  // A mirror on y = 0 and a sphere above it; rays from the eye aimed at points of the sphere's
  // mirror image (the sphere reflected in y = 0) must, after the bounce, hit the real sphere at
  // the mirror image of those points.
  Scene s;
  s.materials.push_back(mirror(1.0f));
  const std::uint32_t ball = s.add_material(plain("ball", glm::vec3(0.2f, 0.3f, 0.4f), {0, 0, 0}));
  add_quad(s, {-10, 0, 10}, {10, 0, 10}, {10, 0, -10}, {-10, 0, -10}, 0);
  const dvec3 c(2.0, 1.0, 0.25);
  const double r = 0.5;
  s.spheres.push_back({glm::vec3(c), float(r), ball});
  const dvec3 c_mirror(c.x, -c.y, c.z);
  const dvec3 eye(-2.0, 1.0, 0.0);

  const ReferenceTracer tracer(s);
  RefShadeOptions opt;
  opt.max_bounces = 1;
  int checked = 0;
  for (double a = -1.0; a <= 1.0; a += 0.25)
    for (double b = -1.0; b <= 1.0; b += 0.25) {
      // A point of the mirror image facing the eye: the line from the eye enters the image there.
      const dvec3 n = glm::normalize(glm::normalize(eye - c_mirror) + dvec3(0.0, a, b) * 0.6);
      const dvec3 target = c_mirror + r * n;
      if (glm::dot(n, target - eye) >= 0.0) continue;
      std::vector<RefTracedRay> log;
      const RefSample smp =
          reference_trace(tracer, ray_towards(eye, target), {}, dvec3(0.0), opt, &log);
      ASSERT_EQ(log.size(), 2u);
      EXPECT_TRUE(log[0].hit.prim == 0 || log[0].hit.prim == 1);  // the mirror
      EXPECT_NEAR(hit_point(log[0]).y, 0.0, 1e-12);
      ASSERT_EQ(log[1].kind, RefRayKind::Reflection);
      ASSERT_EQ(log[1].hit.prim, 2) << "the reflected ray misses the sphere";
      const dvec3 expect(target.x, -target.y, target.z);
      const dvec3 got = hit_point(log[1]);
      // The reflected ray starts 1e-9 x 10 (the mirror's extent) above the mirror, which moves its
      // hit by about that much; the rest is double rounding.
      EXPECT_NEAR(glm::length(got - expect), 0.0, 3e-8);
      // The mirror adds nothing of its own, so the pixel is the ball's ambient colour.
      EXPECT_NEAR(smp.color.x, 0.2f, 1e-12);
      EXPECT_NEAR(smp.color.z, 0.4f, 1e-12);
      EXPECT_EQ(smp.rays, (RefRayCounts{1, 0, 1, 0}));
      ++checked;
    }
  EXPECT_GT(checked, 20);
}

TEST(ReferenceEffects, ReflectKeepsTheAngle) {
  std::mt19937 rng(3);
  std::normal_distribution<double> g;
  for (int i = 0; i < 1000; ++i) {
    dvec3 d = glm::normalize(dvec3(g(rng), g(rng), g(rng)));
    dvec3 n = glm::normalize(dvec3(g(rng), g(rng), g(rng)));
    if (glm::dot(d, n) > 0.0) n = -n;
    const dvec3 r = rd::reflect(d, n);
    EXPECT_NEAR(glm::dot(r, n), -glm::dot(d, n), 1e-14);
    EXPECT_NEAR(glm::length(r), 1.0, 1e-14);
    EXPECT_NEAR(glm::length(r - glm::dot(r, n) * n - (d - glm::dot(d, n) * n)), 0.0, 1e-14);
  }
}

TEST(ReferenceEffects, SecondaryRaysNeverHitTheSurfaceTheyLeave) {
  // A mirror ball, a glass ball and a mirror triangle, near the origin and far from it (where the
  // offset, relative to the coordinates, is larger in absolute terms). A reflection off a convex
  // or flat surface cannot meet that surface again, and a ray refracted into a ball meets it
  // again only across it, so any such hit is the surface seen by its own secondary ray.
  for (float shift : {0.0f, 1000.0f}) {
    Scene s;
    s.materials.push_back(mirror(1.0f));
    const std::uint32_t gl = s.add_material(glass());
    const glm::vec3 o(shift, -shift, 0.5f * shift);
    s.vertices = {o + glm::vec3(-3, -1, -3), o + glm::vec3(3, -1, -3), o + glm::vec3(0, -1, 3)};
    s.triangles.push_back({{0, 1, 2}, 0});
    s.spheres.push_back({o + glm::vec3(-1.1f, 0, 0), 1.0f, 0});
    s.spheres.push_back({o + glm::vec3(1.1f, 0, 0), 1.0f, gl});
    const ReferenceTracer tracer(s);
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    RefShadeOptions opt;
    opt.max_bounces = 1;
    int secondary = 0;
    for (int i = 0; i < 3000; ++i) {
      const dvec3 eye = dvec3(o) + dvec3(u(rng) * 4.0, 2.0 + u(rng), 6.0);
      const dvec3 at = dvec3(o) + dvec3(u(rng) * 2.5, u(rng) * 1.2 - 0.3, u(rng) * 1.2);
      std::vector<RefTracedRay> log;
      reference_trace(tracer, ray_towards(eye, at), {}, dvec3(0.0), opt, &log);
      const std::int32_t own = log[0].hit.prim;
      for (std::size_t k = 1; k < log.size(); ++k, ++secondary) {
        if (log[k].kind == RefRayKind::Reflection) {
          EXPECT_NE(log[k].hit.prim, own) << "reflection off prim " << own << " hit it again";
        } else if (log[k].hit.prim == own) {
          EXPECT_GT(log[k].hit.t * glm::length(log[k].ray.dir), 1e-3) << "refraction self-hit";
        }
      }
    }
    EXPECT_GT(secondary, 2000);
  }
}

// --- Refraction ------------------------------------------------------------------------------

TEST(ReferenceEffects, RefractionObeysSnell) {
  std::mt19937 rng(5);
  std::normal_distribution<double> g;
  int refracted = 0, tir = 0;
  for (double n1n2 : {1.0 / 1.5, 1.5, 1.0 / 1.33, 1.33, 1.0}) {
    for (int i = 0; i < 2000; ++i) {
      dvec3 d = glm::normalize(dvec3(g(rng), g(rng), g(rng)));
      dvec3 n = glm::normalize(dvec3(g(rng), g(rng), g(rng)));
      if (glm::dot(d, n) > 0.0) n = -n;
      dvec3 t;
      const double sin1 = sin_between(d, n);
      if (!rd::refract(d, n, n1n2, &t)) {
        EXPECT_GE(n1n2 * sin1, 1.0 - 1e-12);  // refused only past the critical angle
        ++tir;
        continue;
      }
      ++refracted;
      // n1 sin(theta1) = n2 sin(theta2), divided by n2.
      EXPECT_NEAR(n1n2 * sin1, sin_between(t, n), 1e-12);
      EXPECT_NEAR(glm::length(t), 1.0, 1e-12);
      EXPECT_LT(glm::dot(t, n), 0.0);                          // onward, through the surface
      EXPECT_NEAR(glm::dot(t, glm::cross(d, n)), 0.0, 1e-12);  // in the plane of incidence
    }
  }
  // Past the critical angle for the denser-to-rarer indices (about 3 of 4 random directions).
  EXPECT_GT(refracted, 6000);
  EXPECT_GT(tir, 2000);
}

TEST(ReferenceEffects, GlassSpherePathObeysSnellInAndOut) {
  // A ray through a glass ball: at the entry the refracted ray bends by 1 -> 1.5, at the exit by
  // 1.5 -> 1, with the outward normals of the sphere at the two points.
  Scene s;
  s.materials.push_back(glass());
  const dvec3 c(0.5, -0.25, 0.0);
  s.spheres.push_back({glm::vec3(c), 1.0f, 0});
  const ReferenceTracer tracer(s);
  RefShadeOptions opt;
  opt.max_bounces = 2;
  for (double h : {0.1, 0.3, 0.55, 0.8}) {
    std::vector<RefTracedRay> log;
    reference_trace(tracer, RefRay{c + dvec3(-5.0, h, 0.2), dvec3(1.0, 0.0, 0.0)}, {}, dvec3(0.0),
                    opt, &log);
    const auto refr = of_kind(log, RefRayKind::Refraction);
    ASSERT_EQ(refr.size(), 2u) << "h " << h;
    const RefTracedRay& in = *refr[0];
    const RefTracedRay& out = *refr[1];
    ASSERT_EQ(in.depth, 1u);
    ASSERT_EQ(out.depth, 2u);
    const dvec3 n_in = glm::normalize(in.ray.org - c), n_out = glm::normalize(out.ray.org - c);
    EXPECT_NEAR(1.0 * sin_between(dvec3(1, 0, 0), n_in), 1.5 * sin_between(in.ray.dir, n_in),
                1e-12);
    EXPECT_NEAR(1.5 * sin_between(in.ray.dir, n_out), 1.0 * sin_between(out.ray.dir, n_out), 1e-12);
    // The secondary origins lie on the sphere up to the offset, on the far side at the entry
    // (inside) and on the far side at the exit (outside).
    EXPECT_LT(glm::length(in.ray.org - c), 1.0);
    EXPECT_GT(glm::length(out.ray.org - c), 1.0);
    EXPECT_NEAR(glm::length(in.ray.org - c), 1.0, 1e-8);
    // The exit ray leaves the ball: it hits nothing.
    EXPECT_LT(out.hit.prim, 0);
  }
}

// --- Fresnel ---------------------------------------------------------------------------------

TEST(ReferenceEffects, FresnelKnownValues) {
  // Normal incidence: ((n - 1) / (n + 1))^2 = 0.04 for n = 1.5, from either side.
  EXPECT_NEAR(rd::fresnel_dielectric(1.0, 1.0 / 1.5).reflectance, 0.04, 1e-15);
  EXPECT_NEAR(rd::fresnel_dielectric(1.0, 1.5).reflectance, 0.04, 1e-15);
  // Brewster's angle, tan(theta_B) = n2 / n1: the p-polarised reflection vanishes.
  for (double eta : {1.0 / 1.5, 1.5, 1.0 / 1.33}) {
    const rd::Fresnel f = rd::fresnel_dielectric(std::cos(std::atan(1.0 / eta)), eta);
    EXPECT_FALSE(f.total_internal);
    EXPECT_NEAR(f.r_p, 0.0, 1e-15) << "eta " << eta;
    EXPECT_GT(std::fabs(f.r_s), 0.1);
  }
  // The textbook values at 45 degrees from air into n = 1.5: R_s 0.0920, R_p 0.0085.
  const rd::Fresnel f45 = rd::fresnel_dielectric(std::cos(kPi / 4.0), 1.0 / 1.5);
  EXPECT_NEAR(f45.r_s * f45.r_s, 0.0920, 5e-5);
  EXPECT_NEAR(f45.r_p * f45.r_p, 0.0085, 5e-5);
}

TEST(ReferenceEffects, FresnelConservesEnergyAndMatchesTheAngleForm) {
  for (double eta : {1.0 / 1.5, 1.5, 1.0 / 1.33, 1.33}) {
    for (int deg = 0; deg < 90; ++deg) {
      const double th_i = deg * kPi / 180.0, cos_i = std::cos(th_i);
      const rd::Fresnel f = rd::fresnel_dielectric(cos_i, eta);
      if (eta * std::sin(th_i) >= 1.0) {
        EXPECT_TRUE(f.total_internal);
        continue;
      }
      ASSERT_FALSE(f.total_internal) << eta << " " << deg;
      // Transmittance from the transmission amplitudes, independently of 1 - F: per
      // polarisation T = (n2 cos_t) / (n1 cos_i) t^2, with t_s = 2 n1 cos_i / (n1 cos_i + n2
      // cos_t) and t_p = 2 n1 cos_i / (n2 cos_i + n1 cos_t); both divided through by n2.
      const double ct = f.cos_t;
      const double t_s = 2.0 * eta * cos_i / (eta * cos_i + ct);
      const double t_p = 2.0 * eta * cos_i / (cos_i + eta * ct);
      const double k = ct / (eta * cos_i);
      EXPECT_NEAR(f.r_s * f.r_s + k * t_s * t_s, 1.0, 1e-12);
      EXPECT_NEAR(f.r_p * f.r_p + k * t_p * t_p, 1.0, 1e-12);
      const double transmitted = 0.5 * k * (t_s * t_s + t_p * t_p);
      EXPECT_NEAR(f.reflectance + transmitted, 1.0, 1e-12);
      EXPECT_NEAR(f.transmittance, transmitted, 1e-12);
      // Snell in the cosines, and the angle form of Fresnel's equations (away from normal
      // incidence, where it is 0 / 0).
      const double th_t = std::acos(ct);
      EXPECT_NEAR(std::sin(th_t), eta * std::sin(th_i), 1e-12);
      if (deg == 0) continue;
      const double rs = std::sin(th_i - th_t) / std::sin(th_i + th_t);
      const double rp = std::tan(th_i - th_t) / std::tan(th_i + th_t);
      EXPECT_NEAR(f.r_s * f.r_s, rs * rs, 1e-12) << eta << " " << deg;
      EXPECT_NEAR(f.r_p * f.r_p, rp * rp, 1e-12) << eta << " " << deg;
    }
  }
}

TEST(ReferenceEffects, TotalInternalReflectionPastTheCriticalAngle) {
  const double crit = std::asin(1.0 / 1.5);
  EXPECT_FALSE(rd::fresnel_dielectric(std::cos(crit - 1e-6), 1.5).total_internal);
  const rd::Fresnel f = rd::fresnel_dielectric(std::cos(crit + 1e-6), 1.5);
  EXPECT_TRUE(f.total_internal);
  EXPECT_EQ(f.reflectance, 1.0);
  EXPECT_EQ(f.transmittance, 0.0);
  dvec3 t;
  const double s = std::sin(crit + 1e-6);
  EXPECT_FALSE(rd::refract(dvec3(s, -std::cos(crit + 1e-6), 0.0), dvec3(0, 1, 0), 1.5, &t));
  // From air there is no critical angle.
  EXPECT_FALSE(rd::fresnel_dielectric(std::cos(crit + 1e-6), 1.0 / 1.5).total_internal);

  // In the renderer: a ray inside a glass ball meeting its surface at 53.1 degrees (cos 0.6, past
  // the critical 41.8) only reflects, with all the transmitted weight; at 30 degrees it refracts.
  Scene sc;
  sc.materials.push_back(glass());
  sc.spheres.push_back({glm::vec3(0.0f), 1.0f, 0});
  const ReferenceTracer tracer(sc);
  RefShadeOptions opt;
  opt.max_bounces = 1;
  std::vector<RefTracedRay> log;
  RefSample tir =
      reference_trace(tracer, RefRay{dvec3(0, 0.8, 0), dvec3(1, 0, 0)}, {}, dvec3(0.0), opt, &log);
  EXPECT_EQ(tir.rays, (RefRayCounts{1, 0, 1, 0}));
  const auto refl = of_kind(log, RefRayKind::Reflection);
  ASSERT_EQ(refl.size(), 1u);
  EXPECT_EQ(refl[0]->weight, 1.0);
  const RefSample through =
      reference_trace(tracer, RefRay{dvec3(0, 0.5, 0), dvec3(1, 0, 0)}, {}, dvec3(0.0), opt);
  EXPECT_EQ(through.rays, (RefRayCounts{1, 0, 1, 1}));
}

// --- Shadows ---------------------------------------------------------------------------------

struct ShadowScene {
  Scene s;
  std::vector<OctLight> lights{light_at({0.0f, 3.0f, 0.0f}, {0.9f, 0.8f, 0.7f})};
  ShadowScene(float occluder_transparency) {
    s.materials.push_back(
        plain("ground", {0.1f, 0.15f, 0.2f}, {0.5f, 0.6f, 0.7f}, {0.25f, 0.25f, 0.25f}));
    s.materials[0].shininess = 8.0f;
    Material occ = plain("occluder", {0.0f, 0.0f, 0.0f}, {0.5f, 0.5f, 0.5f});
    occ.transparency = occluder_transparency;
    const std::uint32_t om = s.add_material(occ);
    add_quad(s, {-5, 0, 5}, {5, 0, 5}, {5, 0, -5}, {-5, 0, -5}, 0);
    add_quad(s, {-0.5f, 1, 0.5f}, {0.5f, 1, 0.5f}, {0.5f, 1, -0.5f}, {-0.5f, 1, -0.5f}, om);
  }
};

TEST(ReferenceEffects, OccludedPointIsAmbientOnlyAndItsNeighbourIsLit) {
  for (float occ_t : {0.0f, 1.0f}) {  // a transparent occluder blocks the light all the same
    ShadowScene sh(occ_t);
    const ReferenceTracer tracer(sh.s);
    const Material& g = sh.s.materials[0];
    RefShadeOptions opt;
    // Under the occluder: the line to the light at (0, 3, 0) crosses it at y = 1. The eye ray
    // passes beneath the occluder.
    const RefSample dark = reference_trace(tracer, ray_towards({3, 0.5, 0.1}, {0, 0, 0.1}),
                                           sh.lights, dvec3(0.0), opt);
    EXPECT_EQ(dark.hit.prim / 2, 0);
    EXPECT_EQ(dark.rays.shadow, 1u);
    EXPECT_EQ(dark.color, dvec3(g.ambient));

    // Beside it at (2, 0, 0.1): the line to the light crosses y = 1 at x = 1.33, clear of it.
    const dvec3 eye(4, 0.5, 0.1), p(2, 0, 0.1), lp(0, 3, 0), lc(0.9f, 0.8f, 0.7f);
    const RefSample lit = reference_trace(tracer, ray_towards(eye, p), sh.lights, dvec3(0.0), opt);
    const dvec3 n(0, 1, 0), l = glm::normalize(lp - p), v = glm::normalize(eye - p);
    const dvec3 r = 2.0 * glm::dot(n, l) * n - l;
    const dvec3 expect = dvec3(g.ambient) + dvec3(g.diffuse) * lc * glm::dot(n, l) +
                         dvec3(g.specular) * lc * std::pow(glm::dot(r, v), 8.0);
    EXPECT_NEAR(glm::length(lit.color - expect), 0.0, 1e-9);
    EXPECT_EQ(lit.rays.shadow, 1u);

    // Without the SHADOWS bit the occluded point is lit too, and no shadow ray is traced; without
    // SPECULAR the highlight goes.
    opt.features = OCT_FEATURE_ALL & ~OCT_FEATURE_SHADOWS;
    const RefSample unshadowed = reference_trace(tracer, ray_towards({3, 0.5, 0.1}, {0, 0, 0.1}),
                                                 sh.lights, dvec3(0.0), opt);
    EXPECT_EQ(unshadowed.rays.shadow, 0u);
    EXPECT_GT(unshadowed.color.x, dark.color.x + 0.1);
    opt.features = OCT_FEATURE_ALL & ~OCT_FEATURE_SPECULAR;
    const RefSample matte =
        reference_trace(tracer, ray_towards(eye, p), sh.lights, dvec3(0.0), opt);
    EXPECT_NEAR(glm::length(matte.color -
                            (expect - dvec3(g.specular) * lc * std::pow(glm::dot(r, v), 8.0))),
                0.0, 1e-9);
  }
}

TEST(ReferenceEffects, LightBehindTheSurfaceCastsNoShadowRay) {
  ShadowScene sh(0.0f);
  sh.lights = {light_at({0.0f, -3.0f, 0.0f})};
  const ReferenceTracer tracer(sh.s);
  const RefSample smp = reference_trace(tracer, ray_towards({4, 0.5, 0.1}, {2, 0, 0.1}), sh.lights,
                                        dvec3(0.0), RefShadeOptions{});
  EXPECT_EQ(smp.rays.shadow, 0u);
  EXPECT_EQ(smp.color, dvec3(sh.s.materials[0].ambient));
}

// --- Counts and cut-offs ---------------------------------------------------------------------

// A small room: a floor, a ball, optionally a mirror wall and a glass ball, seen from the front.
Scene test_room(bool effects) {
  Scene s;
  s.materials.push_back(
      plain("floor", {0.05f, 0.05f, 0.05f}, {0.6f, 0.6f, 0.6f}, {0.2f, 0.2f, 0.2f}));
  const std::uint32_t red = s.add_material(plain("red", {0.05f, 0, 0}, {0.8f, 0.1f, 0.1f}));
  add_quad(s, {-3, -1, 3}, {3, -1, 3}, {3, -1, -3}, {-3, -1, -3}, 0);
  s.spheres.push_back({{-0.6f, -0.3f, 0.0f}, 0.7f, red});
  if (effects) {
    const std::uint32_t mir = s.add_material(mirror(0.8f, {0.02f, 0.02f, 0.02f}));
    const std::uint32_t gl = s.add_material(glass());
    add_quad(s, {-3, -1, -2}, {3, -1, -2}, {3, 3, -2}, {-3, 3, -2}, mir);
    s.spheres.push_back({{0.9f, -0.4f, 0.6f}, 0.6f, gl});
  }
  s.lights.push_back({{1.0f, 4.0f, 3.0f}, {1.0f, 1.0f, 1.0f}});
  s.camera = Camera{{0.0f, 0.5f, 5.0f}, {0.0f, -0.3f, 0.0f}, {0.0f, 1.0f, 0.0f}, 45.0f};
  s.background = {0.1f, 0.2f, 0.3f};
  return s;
}

FrameParams frame_of(const Scene& s, std::uint32_t w, std::uint32_t h, bool lights = true) {
  return make_frame(*s.camera, lights ? s.lights : std::vector<PointLight>{}, s.background, w, h);
}

TEST(ReferenceEffects, CountsFollowTheScene) {
  const Scene plain_room = test_room(false);
  const FrameParams f = frame_of(plain_room, 32, 32);
  for (std::uint32_t mask : {plain_room.features(), std::uint32_t(OCT_FEATURE_ALL)}) {
    const RefImage img = reference_image(plain_room, f, RefShadeOptions{mask, 5, 1e-3});
    const RefRayCounts t = img.total();
    EXPECT_EQ(t.primary, 32u * 32u);
    EXPECT_GT(t.shadow, 0u);
    EXPECT_EQ(t.reflection, 0u) << "no mirror or glass, yet reflection rays";
    EXPECT_EQ(t.refraction, 0u) << "no glass, yet refraction rays";
  }
  const RefImage dark = reference_image(plain_room, frame_of(plain_room, 32, 32, false));
  EXPECT_EQ(dark.total().shadow, 0u) << "no lights, yet shadow rays";

  const Scene room = test_room(true);
  const FrameParams fe = frame_of(room, 32, 32);
  const RefRayCounts all = reference_image(room, fe).total();
  EXPECT_GT(all.reflection, 0u);
  EXPECT_GT(all.refraction, 0u);
  const RefRayCounts none =
      reference_image(room, fe, RefShadeOptions{OCT_FEATURE_ALL, 0, 1e-3}).total();
  EXPECT_EQ(none.primary, 32u * 32u);
  EXPECT_EQ(none.reflection + none.refraction, 0u) << "max_bounces 0 traced secondary rays";
  EXPECT_GT(none.shadow, 0u);
  const RefRayCounts masked =
      reference_image(
          room, fe,
          RefShadeOptions{OCT_FEATURE_ALL & ~(OCT_FEATURE_REFLECTION | OCT_FEATURE_REFRACTION), 5,
                          1e-3})
          .total();
  EXPECT_EQ(masked.reflection + masked.refraction, 0u);
  EXPECT_EQ(masked.shadow, none.shadow);  // the same primary hits, the same lights
}

TEST(ReferenceEffects, FacingMirrorsStopAtTheWeightCutOff) {
  // Two mirrors of reflectivity 0.5 facing each other across z = 0; a ray bouncing between them
  // carries weight 0.5^k after k bounces. With min_weight 1e-3 the last pushed ray has 0.5^9
  // (1.95e-3; 0.5^10 is 9.8e-4), well before max_bounces 16.
  Scene s;
  s.materials.push_back(mirror(0.5f, {0.1f, 0.1f, 0.1f}));
  add_quad(s, {-2, -2, -1}, {2, -2, -1}, {2, 2, -1}, {-2, 2, -1}, 0);  // faces +z
  add_quad(s, {-2, -2, 1}, {-2, 2, 1}, {2, 2, 1}, {2, -2, 1}, 0);      // faces -z
  const ReferenceTracer tracer(s);
  const RefRay start{dvec3(0.3, 0.1, 0.0), dvec3(0.0, 0.0, -1.0)};
  std::vector<RefTracedRay> log;
  const RefSample cut = reference_trace(tracer, start, {}, dvec3(0.0),
                                        RefShadeOptions{OCT_FEATURE_ALL, 16, 1e-3}, &log);
  EXPECT_EQ(cut.rays, (RefRayCounts{1, 0, 9, 0}));
  ASSERT_EQ(log.size(), 10u);
  for (std::size_t k = 0; k < log.size(); ++k) {
    EXPECT_EQ(log[k].depth, k);
    EXPECT_EQ(log[k].weight, std::ldexp(1.0, -int(k)));
    EXPECT_GE(log[k].hit.prim, 0);
  }
  // Every hit adds its weight times the ambient 0.1: 0.1 (2 - 0.5^9).
  EXPECT_NEAR(cut.color.x, double(0.1f) * (2.0 - std::ldexp(1.0, -9)), 1e-15);
  // A smaller cut-off lets max_bounces decide; max_bounces 0 traces no secondary ray at all.
  EXPECT_EQ(
      reference_trace(tracer, start, {}, dvec3(0.0), RefShadeOptions{OCT_FEATURE_ALL, 16, 1e-7})
          .rays.reflection,
      16u);
  EXPECT_EQ(
      reference_trace(tracer, start, {}, dvec3(0.0), RefShadeOptions{OCT_FEATURE_ALL, 0, 1e-3})
          .rays,
      (RefRayCounts{1, 0, 0, 0}));
}

TEST(ReferenceEffects, ImagePrimaryHitsAreTheReferenceHits) {
  const Scene room = test_room(true);
  const FrameParams f = frame_of(room, 24, 16);
  const std::vector<OctRay> rays = camera_rays(f);
  const RefImage img = reference_image(room, f);
  const ReferenceTracer tracer(room);
  ASSERT_EQ(img.hits.size(), rays.size());
  int misses = 0;
  for (std::size_t i = 0; i < rays.size(); ++i) {
    const RefHit h = tracer.closest(rays[i]);
    EXPECT_EQ(img.hits[i].prim, h.prim);
    EXPECT_EQ(img.hits[i].t, h.t);
    if (h.prim < 0) {
      ++misses;
      EXPECT_EQ(img.color[i], (std::array<double, 3>{0.1f, 0.2f, 0.3f}));
    }
  }
  EXPECT_GT(misses, 0);
}

// --- Image comparisons -----------------------------------------------------------------------

OctPixel pixel(float r, float g, float b) {
  OctPixel p{};
  p.color = float4{r, g, b, 1.0f};
  return p;
}

TEST(ReferenceEffects, ImageComparisons) {
  const std::vector<std::array<double, 3>> a{{0.5, 0.25, 1.5}, {0.0, 0.0, 0.0}, {0.1, 0.2, 0.3}};
  std::vector<OctPixel> b{pixel(0.5f, 0.25f, 1.0f), pixel(0, 0, 0), pixel(0.1f, 0.2f, 0.3f)};
  // Clamped to [0, 1], so 1.5 against 1 is no difference; 0.1f against 0.1 is a rounding.
  EXPECT_GT(image_psnr_rgb(a, b), 140.0);
  EXPECT_EQ(image_diff_fraction(a, b, 1e-6), 0.0);
  b[1] = pixel(0.1f, 0.0f, 0.0f);
  // mse = 0.1f^2 / 9 (plus roundings): about 29.54 dB.
  EXPECT_NEAR(image_psnr_rgb(a, b), 10.0 * std::log10(9.0 / (0.1 * 0.1)), 1e-5);
  EXPECT_NEAR(image_diff_fraction(a, b, 0.05), 1.0 / 3.0, 1e-15);
  EXPECT_EQ(image_diff_fraction(a, b, 0.2), 0.0);
  // The same answer as image_psnr where the double image is float-exact.
  std::vector<OctPixel> af;
  std::vector<std::array<double, 3>> ad;
  for (const OctPixel& p : b) {
    af.push_back(pixel(p.color.x * 0.5f, p.color.y, 0.75f));
    ad.push_back({p.color.x * 0.5f, p.color.y, 0.75f});
  }
  EXPECT_EQ(image_psnr_rgb(ad, b), image_psnr(af, b));
  EXPECT_THROW(image_psnr_rgb(ad, {}), Error);
  EXPECT_THROW(image_diff_fraction({}, {}, 0.1), Error);
}

}  // namespace
}  // namespace octrace
