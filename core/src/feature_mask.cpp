#include "octrace/feature_mask.h"

#include <fmt/format.h>

#include <string_view>

#include "octrace/error.h"
#include "octrace/kernel_types.h"

namespace octrace {

namespace {

struct FeatureName {
  std::uint32_t bit;
  const char* name;
};

// In bit order, so feature_names lists them the way the mask reads.
constexpr FeatureName kFeatureNames[] = {
    {OCT_FEATURE_TRIANGLES, "triangles"},   {OCT_FEATURE_SPHERES, "spheres"},
    {OCT_FEATURE_SHADOWS, "shadows"},       {OCT_FEATURE_REFLECTION, "reflection"},
    {OCT_FEATURE_REFRACTION, "refraction"}, {OCT_FEATURE_SPECULAR, "specular"}};

constexpr std::uint32_t kPrimitiveKinds = OCT_FEATURE_TRIANGLES | OCT_FEATURE_SPHERES;

std::string known_names() {
  std::string s;
  for (const auto& f : kFeatureNames) s += std::string(s.empty() ? "" : ", ") + f.name;
  return s;
}

}  // namespace

std::uint32_t parse_features(const std::string& text, std::uint32_t scene_mask) {
  if (text == "auto") return scene_mask;
  if (text == "all") return OCT_FEATURE_ALL;
  std::uint32_t mask = 0;
  std::string_view rest = text;
  for (;;) {
    const std::size_t comma = rest.find(',');
    const std::string_view name = rest.substr(0, comma);
    if (name.empty())
      throw OptionError("--features", fmt::format("'{}' has an empty feature name; expected auto, "
                                                  "all or a comma-separated list of {}",
                                                  text, known_names()));
    std::uint32_t bit = 0;
    for (const auto& f : kFeatureNames)
      if (name == f.name) bit = f.bit;
    if (bit == 0) {
      // auto and all stand for a whole mask, so they cannot be combined with names.
      const bool whole = name == "auto" || name == "all";
      throw OptionError("--features",
                        whole ? fmt::format("'{}' stands alone and cannot be part of a list", name)
                              : fmt::format("unknown feature '{}' (known: auto, all, or a "
                                            "comma-separated list of {})",
                                            name, known_names()));
    }
    mask |= bit;
    if (comma == std::string_view::npos) break;
    rest.remove_prefix(comma + 1);
  }
  for (const auto& f : kFeatureNames)
    if ((f.bit & kPrimitiveKinds & scene_mask) && !(mask & f.bit))
      throw OptionError("--features",
                        fmt::format("the scene has {0}, so the list must include '{0}'; without it "
                                    "they would not be drawn",
                                    f.name));
  return mask;
}

std::vector<std::string> feature_names(std::uint32_t mask) {
  std::vector<std::string> names;
  for (const auto& f : kFeatureNames)
    if (mask & f.bit) names.emplace_back(f.name);
  return names;
}

}  // namespace octrace
