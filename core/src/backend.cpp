#include "octrace/backend.h"

#include <fmt/format.h>

#include "octrace/error.h"
#include "octrace/octree_layout.h"

namespace octrace {

void check_backend_supports(const Backend& b, const OctSceneInfo& info) {
  if (info.layout >= OCT_LAYOUT_COUNT || !(b.supported_layouts() & (1u << info.layout)))
    throw Error(fmt::format("backend {} does not support layout {}", b.name(),
                            info.layout < OCT_LAYOUT_COUNT
                                ? layout_name(static_cast<Layout>(info.layout))
                                : "unknown"));
  if (info.traversal >= OCT_TRAVERSAL_COUNT || !(b.supported_traversals() & (1u << info.traversal)))
    throw Error(fmt::format("backend {} does not support traversal {}", b.name(),
                            info.traversal < OCT_TRAVERSAL_COUNT
                                ? traversal_name(static_cast<Traversal>(info.traversal))
                                : "unknown"));
}

RayCounts count_rays(const std::vector<OctPixel>& pixels) {
  RayCounts c;
  for (const OctPixel& p : pixels) {
    c.primary += p.rays_primary;
    c.shadow += p.rays_shadow;
    c.reflection += p.rays_reflection;
    c.refraction += p.rays_refraction;
  }
  return c;
}

}  // namespace octrace
