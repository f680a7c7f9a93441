// The kernel's optics (core/kernel/integrator/path.h) compiled on the host: Snell's law for the
// refracted direction, the mirror direction, Fresnel reflectance against the double-precision
// reference's independent formula (core/src/reference_image.cpp), and total internal reflection
// past the critical angle.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "octrace/host_kernel.h"
#include "octrace/reference_image.h"

namespace octrace {
namespace {

OctVec3 unit(float x, float y, float z) { return vec3_normalize(vec3_make(x, y, z)); }

double sin_between(OctVec3 a, OctVec3 b) {
  const OctVec3 c = vec3_cross(a, b);
  return std::sqrt(static_cast<double>(vec3_dot(c, c)));
}

TEST(KernelOptics, RefractionObeysSnellAndFresnelMatchesTheReference) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  const OctVec3 n = unit(0.2f, 1.0f, -0.1f);  // facing the incoming side
  int refracted = 0, total = 0;
  for (int i = 0; i < 2000; ++i) {
    OctVec3 d = unit(u(rng), u(rng), u(rng));
    if (vec3_dot(d, n) >= -1e-3f) continue;  // must travel against n
    for (float ior : {1.33f, 1.5f, 2.4f}) {
      for (bool entering : {true, false}) {
        const float eta = entering ? 1.0f / ior : ior;
        const float cos_i = -vec3_dot(d, n);
        float cos_t = -1.0f;
        const float f = fresnel_dielectric(cos_i, eta, &cos_t);
        const reference_detail::Fresnel ref = reference_detail::fresnel_dielectric(cos_i, eta);
        ASSERT_EQ(f == 1.0f, ref.total_internal) << "cos_i " << cos_i << " eta " << eta;
        // F is ill-conditioned near the critical angle (dF/dcos_t grows as 1 / cos_t), so the float
        // kernel is held to a few ulps scaled by that condition number.
        EXPECT_NEAR(f, ref.reflectance, 2e-6 + 1e-6 / std::max(ref.cos_t, 1e-3))
            << "cos_i " << cos_i << " eta " << eta;
        if (f == 1.0f) {
          ++total;
          // Past the critical angle: sin_t would exceed 1.
          EXPECT_GE(eta * std::sqrt(1.0 - cos_i * cos_i), 1.0 - 1e-6);
          continue;
        }
        ++refracted;
        const OctVec3 t = refract_direction(d, n, eta, cos_i, cos_t);
        EXPECT_NEAR(vec3_dot(t, t), 1.0, 1e-5) << "the refracted direction is unit";
        EXPECT_LT(vec3_dot(t, n), 0.0f) << "it crosses to the far side";
        // n1 sin(theta_i) = n2 sin(theta_t), i.e. sin_t = eta sin_i.
        EXPECT_NEAR(sin_between(t, n), eta * sin_between(d, n), 2e-6);
      }
    }
  }
  EXPECT_GT(refracted, 1000);
  EXPECT_GT(total, 100) << "leaving the denser medium must hit total internal reflection";
}

TEST(KernelOptics, MirrorKeepsTheAngleAndTheSide) {
  const OctVec3 n = unit(0.0f, 1.0f, 0.0f);
  const OctVec3 d = unit(1.0f, -2.0f, 0.5f);
  const OctVec3 r = reflect_direction(d, n);
  EXPECT_FLOAT_EQ(r.x, d.x);
  EXPECT_FLOAT_EQ(r.y, -d.y);
  EXPECT_FLOAT_EQ(r.z, d.z);
}

TEST(KernelOptics, FresnelAtNormalIncidenceAndBrewster) {
  float cos_t = 0.0f;
  EXPECT_NEAR(fresnel_dielectric(1.0f, 1.0f / 1.5f, &cos_t), 0.04f, 1e-6f);
  EXPECT_FLOAT_EQ(cos_t, 1.0f);
  // At Brewster's angle tan(theta) = n2 / n1 the p-polarised part vanishes: F = r_s^2 / 2.
  const double theta = std::atan(1.5);
  const float f = fresnel_dielectric(static_cast<float>(std::cos(theta)), 1.0f / 1.5f, &cos_t);
  const reference_detail::Fresnel ref =
      reference_detail::fresnel_dielectric(std::cos(theta), 1.0 / 1.5);
  EXPECT_NEAR(ref.r_p, 0.0, 1e-12);
  EXPECT_NEAR(f, 0.5 * ref.r_s * ref.r_s, 1e-6);
}

}  // namespace
}  // namespace octrace
