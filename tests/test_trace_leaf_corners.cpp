// The sparse layout's leaf corners (core/kernel/octree/sparse/format.h, sparse_corners): the
// corners of each leaf reference's triangle in reference order, one row per coordinate, from which
// the TBB backend's packets test eight triangles of a leaf for one lane (traverse_packet.h,
// packet_leaf_blocks). Built by prepare_run for sparse scenes of triangles only; each entry is its
// reference's corner, read here from the primitive records rather than from tri_vertices; the
// upload refuses a wrong entry, a short buffer and corners in a scene with spheres; the backends
// that trace no packets upload none. That the packets get the one-ray walk's hits with them is
// tests/test_backend_packets.cpp's (LeafCornersChangeNoHit there).
#include <gtest/gtest.h>

#include <bit>
#include <string>

#include "octrace/error.h"
#include "octrace/octree_layout.h"
#include "octrace/pipeline.h"
#include "octrace/scenes.h"
#include "test_support.h"

namespace octrace {
namespace {

PreparedScene prepared(const std::string& spec, Layout layout, bool corners = true) {
  PipelineOptions o;
  o.layout = layout;
  o.traversal = Traversal::Ordered;
  o.leaf_corners = corners;
  return prepare_run(load_scene(spec), o).prepared;
}

bool has_corners(const PreparedScene& p) {
  return (p.info.sparse.flags & OCT_SPARSE_LEAF_CORNERS) != 0u;
}

// Coordinate a of corner v of the triangle in slot `slot`, from its primitive record and the
// vertices.
float corner_of(const PreparedScene& p, std::int32_t slot, int v, int a) {
  const OctPrim& prim =
      p.prims[static_cast<std::size_t>(p.slot_prims[static_cast<std::size_t>(slot)])];
  const std::int32_t k = v == 0 ? prim.v0 : (v == 1 ? prim.v1 : prim.v2);
  const float4& c = p.vertices[static_cast<std::size_t>(k)];
  return a == 0 ? c.x : (a == 1 ? c.y : c.z);
}

TEST(LeafCorners, EveryReferencesCornersForTriangleScenesOnly) {
  for (const char* spec : {"builtin:sphere:3", "builtin:boxes"}) {
    SCOPED_TRACE(spec);
    const PreparedScene p = prepared(spec, Layout::Sparse);
    ASSERT_TRUE(has_corners(p));
    const std::uint32_t refs = p.info.sparse.prim_refs;
    const std::size_t stride = OCT_SPARSE_CORNER_STRIDE(refs);
    EXPECT_GE(stride, refs + 8u);
    EXPECT_EQ(stride % 8u, 0u);
    ASSERT_EQ(p.sparse_corners.size(), 9 * stride);
    EXPECT_EQ(sparse_corner_bytes(refs), 9 * stride * sizeof(float));
    std::size_t wrong = 0;
    for (std::uint32_t r = 0; r < stride; ++r)
      for (int v = 0; v < 3; ++v)
        for (int a = 0; a < 3; ++a) {
          const float want =
              r < refs ? corner_of(p, sparse_ref_at(p, p.info.sparse.ref_narrow, r), v, a) : 0.0f;
          const float got = p.sparse_corners[(3 * v + a) * stride + r];
          if (std::bit_cast<std::uint32_t>(want) != std::bit_cast<std::uint32_t>(got) &&
              ++wrong <= 5)
            ADD_FAILURE() << "reference " << r << " corner " << v << " axis " << a << ": " << got
                          << ", want " << want;
        }
    EXPECT_EQ(wrong, 0u);
    // The corners are not the layout's: its bytes are the same without them.
    const PreparedScene off = prepared(spec, Layout::Sparse, false);
    EXPECT_FALSE(has_corners(off));
    EXPECT_EQ(off.sparse_corners.size(), 1u);
    EXPECT_EQ(off.layout_stats.bytes, p.layout_stats.bytes);
    EXPECT_NO_THROW(check_prepared_scene(p, "test"));
  }
  // Spheres (the packet walk's block test is for triangles), and the other layouts.
  for (const char* spec : {"builtin:default", "builtin:points:4000"}) {
    SCOPED_TRACE(spec);
    EXPECT_FALSE(has_corners(prepared(spec, Layout::Sparse)));
  }
  EXPECT_FALSE(has_corners(prepared("builtin:sphere:3", Layout::Hash)));
}

void expect_refused(const PreparedScene& p, const std::string& needle) {
  try {
    check_prepared_scene(p, "test");
    ADD_FAILURE() << "accepted; expected an error naming \"" << needle << "\"";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(LeafCorners, UploadRefusesCornersThatDoNotMatch) {
  const PreparedScene good = prepared("builtin:sphere:3", Layout::Sparse);
  ASSERT_TRUE(has_corners(good));
  const std::size_t stride = OCT_SPARSE_CORNER_STRIDE(good.info.sparse.prim_refs);
  PreparedScene p = good;
  p.sparse_corners[4 * stride + 3] += 1.0f;  // corner 1's y of reference 3
  expect_refused(p, "sparse_corners entry " + std::to_string(4 * stride + 3));
  p = good;
  p.sparse_corners[9 * stride - 1] = 1.0f;  // the padding past the last reference
  expect_refused(p, "sparse_corners entry " + std::to_string(9 * stride - 1));
  p = good;
  p.sparse_corners.resize(9 * stride - 1);
  expect_refused(p, "sparse_corners holds");
  // The flag on a scene with spheres, whose slots the block test would take for triangles.
  PreparedScene spheres = prepared("builtin:default", Layout::Sparse);
  spheres.info.sparse.flags |= OCT_SPARSE_LEAF_CORNERS;
  expect_refused(spheres, "spheres");
}

// A backend that reads no leaf corners uploads one unused entry for them and the info without
// the flag; every other buffer as it is.
TEST(LeafCorners, BackendsWithoutCornersUploadNone) {
  const PreparedScene p = prepared("builtin:sphere:3", Layout::Sparse);
  ASSERT_TRUE(has_corners(p));
  EXPECT_EQ(cornerless_buffer(p, p.sparse_corners).size(), 1u);
  EXPECT_EQ(&cornerless_buffer(p, p.sparse_prims16), &p.sparse_prims16);
  EXPECT_EQ(&cornerless_buffer(p, p.tri_vertices), &p.tri_vertices);
  const OctSceneInfo i = cornerless_info(p.info);
  EXPECT_EQ(i.sparse.flags, p.info.sparse.flags & ~OCT_SPARSE_LEAF_CORNERS);
  EXPECT_NE(i.sparse.flags & OCT_SPARSE_CONTENT_BOXES, 0u);
}

}  // namespace
}  // namespace octrace
