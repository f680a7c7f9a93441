// The sparse layout's leaf references at each of their widths (core/kernel/octree/sparse/format.h:
// 8, 16 or 32 bits, in sparse_prims8, sparse_prims16 or sparse_prims, by the largest reference):
// scenes whose largest slot needs each width trace on every backend here exactly as the hash
// layout does (its leaf lists are a separate 32-bit matrix), and the upload refuses a width out of
// range, a buffer short of the references, and a reference that names no primitive.
#include <gtest/gtest.h>

#include <bit>
#include <memory>
#include <string>
#include <vector>

#include "backend_or_skip.h"
#include "octrace/error.h"
#include "octrace/octree_layout.h"
#include "octrace/pipeline.h"
#include "octrace/registry.h"
#include "octrace/scenes.h"
#include "test_support.h"
#include "trace_on.h"

namespace octrace {
namespace {

PreparedScene prepared(const Scene& s, Layout layout) {
  PipelineOptions o;
  o.layout = layout;
  o.traversal = Traversal::Ordered;
  return prepare_run(s, o).prepared;
}

void expect_widths_trace_like_hash(const std::string& backend_name) {
  std::unique_ptr<Backend> backend = create_backend(backend_name);
  // builtin:boxes: 8-bit references (a few dozen triangles); points:3000: 16-bit;
  // points:70000: 32-bit.
  const std::vector<std::pair<std::string, std::uint32_t>> scenes = {
      {"builtin:boxes", 2u}, {"builtin:points:3000", 1u}, {"builtin:points:70000", 0u}};
  for (const auto& [spec, k] : scenes) {
    SCOPED_TRACE(backend_name + " " + spec);
    const Scene s = load_scene(spec);
    const PreparedScene sparse = prepared(s, Layout::Sparse);
    ASSERT_EQ(sparse.info.sparse.ref_narrow, k) << "the scene no longer needs this width";
    const std::vector<OctRay> rays = test::probe_rays(s, 4096, 11);
    const std::vector<OctHit> a = test::trace_on(*backend, sparse, rays);
    const std::vector<OctHit> b = test::trace_on(*backend, prepared(s, Layout::Hash), rays);
    ASSERT_EQ(a.size(), rays.size());
    ASSERT_EQ(b.size(), rays.size());
    std::size_t hits = 0, differing = 0;
    for (std::size_t i = 0; i < rays.size(); ++i) {
      hits += b[i].prim >= 0;
      if ((a[i].prim != b[i].prim ||
           std::bit_cast<std::uint32_t>(a[i].t) != std::bit_cast<std::uint32_t>(b[i].t)) &&
          ++differing <= 5)
        ADD_FAILURE() << "ray " << i << ": sparse prim " << a[i].prim << " t " << a[i].t
                      << ", hash prim " << b[i].prim << " t " << b[i].t;
    }
    EXPECT_EQ(differing, 0u);
    EXPECT_GT(hits, rays.size() / 8) << "too few hits for the comparison to say much";
  }
}

TEST(SparseReferences, EveryWidthTracesLikeTheHashLayoutOnTbb) {
  expect_widths_trace_like_hash("tbb");
}

TEST(SparseReferences, EveryWidthTracesLikeTheHashLayoutOnOpencl) {
  std::unique_ptr<Backend> probe;
  OCT_BACKEND_OR_SKIP(probe, "opencl");
  expect_widths_trace_like_hash("opencl");
}

TEST(SparseReferences, EveryWidthTracesLikeTheHashLayoutOnCuda) {
  std::unique_ptr<Backend> probe;
  OCT_BACKEND_OR_SKIP(probe, "cuda");
  expect_widths_trace_like_hash("cuda");
}

std::string upload_error(const PreparedScene& p) {
  try {
    check_prepared_scene(p, "test");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(SparseReferences, UploadRefusesAWidthCountOrIdOutOfRange) {
  const PreparedScene good = prepared(load_scene("builtin:boxes"), Layout::Sparse);
  ASSERT_EQ(good.info.sparse.ref_narrow, 2u);
  ASSERT_GT(good.info.sparse.prim_refs, 4u);
  EXPECT_EQ(upload_error(good), "");

  PreparedScene p = good;
  p.info.sparse.ref_narrow = 3u;
  EXPECT_NE(upload_error(p).find("ref_narrow is 3"), std::string::npos) << upload_error(p);

  // Said to be 32-bit references, which the one-entry sparse_prims does not hold.
  p = good;
  p.info.sparse.ref_narrow = 0u;
  EXPECT_NE(upload_error(p).find("sparse_prims entries but the buffer holds 1"), std::string::npos)
      << upload_error(p);

  // The second reference set to the primitive count.
  p = good;
  p.sparse_prims8[1] = static_cast<std::uint8_t>(p.info.prim_count);
  ASSERT_LT(p.info.prim_count, 256u);
  EXPECT_NE(upload_error(p).find("sparse leaf reference 1 names primitive " +
                                 std::to_string(p.info.prim_count)),
            std::string::npos)
      << upload_error(p);
}

}  // namespace
}  // namespace octrace
