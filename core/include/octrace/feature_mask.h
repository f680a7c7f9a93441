// Feature masks as users name them: the `--features` option and the names in --stats-json. The
// bits are OCT_FEATURE_* of core/kernel/base/feature_bits.h; Scene::features() derives a scene's
// own mask. (Not features.h: glibc has a header of that name.)
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace octrace {

// The mask `--features TEXT` asks for, for a scene whose own mask is scene_mask. TEXT is "auto"
// (scene_mask), "all" (OCT_FEATURE_ALL) or a comma-separated list of feature names (triangles,
// spheres, shadows, reflection, refraction, specular). A list must name every primitive kind the
// scene has, since a kernel without that kind would not draw it; effects may be left out (they are
// not simulated) or added (they cost time but change nothing). Throws OptionError("--features")
// for an unknown or empty name or a missing primitive kind.
std::uint32_t parse_features(const std::string& text, std::uint32_t scene_mask);

// The names of the bits set in mask, in bit order ({"triangles", "shadows"}); bits without a name
// are left out.
std::vector<std::string> feature_names(std::uint32_t mask);

}  // namespace octrace
