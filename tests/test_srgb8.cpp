// The display encoding: to_srgb8 (a search in thresholds, core/kernel/display/srgb8.h, the code
// the CUDA display kernel runs too) must equal the sRGB formula it is derived from, for every
// float near a rounding boundary, a dense sample of the rest, and the special values.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>

#include "octrace/image_io.h"

namespace octrace {
namespace {

TEST(Srgb8, ThresholdsAscendAndMarkEachStep) {
  const auto& t = srgb8_thresholds();
  for (unsigned k = 1; k <= 255; ++k) {
    const float v = t[k - 1];
    ASSERT_GT(v, 0.0f) << k;
    ASSERT_LE(v, 1.0f) << k;
    if (k > 1) ASSERT_LT(t[k - 2], v) << k;
    EXPECT_EQ(srgb8_formula(v), k) << k;
    EXPECT_EQ(srgb8_formula(std::nextafter(v, 0.0f)), k - 1) << k;
  }
}

TEST(Srgb8, SearchEqualsTheFormulaAroundEveryBoundaryAndOnASample) {
  const auto& t = srgb8_thresholds();
  std::uint64_t checked = 0, wrong = 0;
  auto check = [&](std::uint32_t bits) {
    const float v = std::bit_cast<float>(bits);
    ++checked;
    if (to_srgb8(v) != srgb8_formula(v) && ++wrong < 5)
      ADD_FAILURE() << "v = " << v << " (bits " << bits << "): to_srgb8 " << int(to_srgb8(v))
                    << ", formula " << int(srgb8_formula(v));
  };
  // 2^16 floats either side of each boundary: where a non-monotone formula or an off-by-one
  // search would show.
  for (float v : t) {
    const std::uint32_t b = std::bit_cast<std::uint32_t>(v);
    for (std::uint32_t d = 0; d < (1u << 16); ++d) {
      check(b + d);
      check(b - d);
    }
  }
  // Every 61st float from 0 to 1.5, so the clamp above 1 is sampled too.
  for (std::uint32_t b = 0; b < std::bit_cast<std::uint32_t>(1.5f); b += 61) check(b);
  EXPECT_EQ(wrong, 0u) << "of " << checked;
}

TEST(Srgb8, SpecialValues) {
  const float inf = std::numeric_limits<float>::infinity();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (float v : {0.0f, -0.0f, -1.0f, 1.0f, 2.0f, 1e30f, -inf, inf, nan, 1e-45f, 0.5f})
    EXPECT_EQ(to_srgb8(v), srgb8_formula(v)) << v;
  EXPECT_EQ(to_srgb8(inf), 0);
  EXPECT_EQ(to_srgb8(nan), 0);
  EXPECT_EQ(to_srgb8(1.0f), 255);
  EXPECT_EQ(to_srgb8(7.0f), 255);
  EXPECT_EQ(to_srgb8(0.5f), 188);
}

}  // namespace
}  // namespace octrace
