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

std::size_t band_pixel_count(const OctFrame& f, const char* backend) {
  if (f.width == 0 || f.height == 0)
    throw Error(fmt::format("{}: render: empty image {}x{}", backend, f.width, f.height));
  if (f.row_count == 0 || f.first_row >= f.height || f.row_count > f.height - f.first_row)
    throw Error(fmt::format("{}: render: rows {} to {} are not inside the {} rows of the image",
                            backend, f.first_row,
                            static_cast<std::uint64_t>(f.first_row) + f.row_count, f.height));
  return static_cast<std::size_t>(f.width) * f.row_count;
}

FrameParams frame_band(const FrameParams& frame, std::uint32_t first_row, std::uint32_t row_count) {
  FrameParams b = frame;
  b.frame.first_row = first_row;
  b.frame.row_count = row_count;
  (void)band_pixel_count(b.frame, "band");
  return b;
}

RenderTimings Backend::render_display(DeviceScene&, const FrameParams&, void*, std::size_t,
                                      RayCounts&) {
  throw Error(
      fmt::format("{}: this backend cannot render into device memory (render_display); "
                  "render() and upload the pixels instead",
                  name()));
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
