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

}  // namespace octrace
