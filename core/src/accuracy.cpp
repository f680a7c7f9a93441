// Parsing and naming of the accuracy knobs (octrace/accuracy.h).
#include "octrace/accuracy.h"

#include <fmt/format.h>

#include <cmath>

#include "octrace/error.h"

namespace octrace {

std::uint32_t accuracy_bits(const AccuracyOptions& a) {
  std::uint32_t bits = 0;
  if (a.triangle == TriangleTest::MollerTrumbore) bits |= OCT_ACCURACY_TRI_MT;
  if (a.sphere == SphereTest::Quadratic) bits |= OCT_ACCURACY_SPHERE_QUADRATIC;
  if (a.box == BoxTest::Plain) bits |= OCT_ACCURACY_BOX_PLAIN;
  return bits;
}

AccuracyOptions accuracy_from_bits(std::uint32_t features) {
  AccuracyOptions a;
  if (features & OCT_ACCURACY_TRI_MT) a.triangle = TriangleTest::MollerTrumbore;
  if (features & OCT_ACCURACY_SPHERE_QUADRATIC) a.sphere = SphereTest::Quadratic;
  if (features & OCT_ACCURACY_BOX_PLAIN) a.box = BoxTest::Plain;
  return a;
}

AccuracyOptions parse_accuracy(const std::string& triangle, const std::string& sphere,
                               const std::string& box) {
  AccuracyOptions a;
  if (triangle == "mt")
    a.triangle = TriangleTest::MollerTrumbore;
  else if (triangle != "watertight")
    throw OptionError("--triangle", fmt::format("'{}' is not watertight or mt", triangle));
  if (sphere == "quadratic")
    a.sphere = SphereTest::Quadratic;
  else if (sphere != "robust")
    throw OptionError("--sphere", fmt::format("'{}' is not robust or quadratic", sphere));
  if (box == "plain")
    a.box = BoxTest::Plain;
  else if (box != "robust")
    throw OptionError("--box", fmt::format("'{}' is not robust or plain", box));
  return a;
}

const char* triangle_test_name(TriangleTest t) {
  return t == TriangleTest::MollerTrumbore ? "mt" : "watertight";
}
const char* sphere_test_name(SphereTest s) {
  return s == SphereTest::Quadratic ? "quadratic" : "robust";
}
const char* box_test_name(BoxTest b) { return b == BoxTest::Plain ? "plain" : "robust"; }

OffsetOptions parse_offset(const std::string& text) {
  OffsetOptions o;
  if (text == "error-bound") return o;
  if (text == "none") {
    o.mode = OCT_OFFSET_NONE;
    return o;
  }
  if (text == "epsilon") {
    o.mode = OCT_OFFSET_EPSILON;
    o.epsilon = kDefaultOffsetEpsilon;
    return o;
  }
  if (text.rfind("epsilon:", 0) == 0) {
    const std::string e = text.substr(8);
    std::size_t used = 0;
    float v = NAN;
    try {
      v = std::stof(e, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (e.empty() || used != e.size() || !std::isfinite(v) || !(v > 0.0f))
      throw OptionError("--offset",
                        fmt::format("'{}': the epsilon must be a finite positive number", text));
    o.mode = OCT_OFFSET_EPSILON;
    o.epsilon = v;
    return o;
  }
  throw OptionError("--offset",
                    fmt::format("'{}' is not error-bound, epsilon, epsilon:E or none", text));
}

std::string offset_name(const OffsetOptions& o) {
  if (o.mode == OCT_OFFSET_NONE) return "none";
  if (o.mode == OCT_OFFSET_EPSILON) return fmt::format("epsilon:{}", o.epsilon);
  return "error-bound";
}

void check_spp(std::uint32_t spp) {
  if (spp < 1 || spp > OCT_MAX_SPP)
    throw OptionError(
        "--spp", fmt::format("{} is not between 1 and the kernel's limit of {}", spp, OCT_MAX_SPP));
}

void apply_frame_accuracy(OctFrame& f, const OffsetOptions& offset, std::uint32_t spp) {
  check_spp(spp);
  f.offset_mode = offset.mode;
  f.offset_epsilon = offset.epsilon;
  f.spp = spp;
  std::uint32_t m = 1;  // the stratum grid's side (camera/camera.h), once per frame
  while ((m + 1) * (m + 1) <= spp) ++m;
  f.spp_grid = m;
}

}  // namespace octrace
