// The one variant list and its chooser (core/include/octrace/kernel_variants.h): every layout and
// traversal has a generic entry, the chooser takes the covering fixed mask with the fewest bits,
// and falls back to the generic entry for masks no fixed one covers.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "octrace/error.h"
#include "octrace/kernel_variants.h"
#include "octrace/octree_layout.h"

namespace octrace {
namespace {

OctSceneInfo info_for(std::uint32_t layout, std::uint32_t traversal, std::uint32_t features) {
  OctSceneInfo i{};
  i.layout = layout;
  i.traversal = traversal;
  i.features = features;
  return i;
}

TEST(KernelVariants, ListCoversEveryLayoutAndTraversalWithAGenericEntry) {
  std::set<std::string> names;
  for (const KernelVariant& v : kernel_variants()) {
    EXPECT_TRUE(names.insert(v.name).second) << "duplicate " << v.name;
    EXPECT_EQ(v.generic, v.features == OCT_FEATURE_ALL) << v.name;
    const std::string prefix = std::string(layout_name(static_cast<Layout>(v.layout))) + "_" +
                               traversal_name(static_cast<Traversal>(v.traversal)) + "_";
    EXPECT_EQ(std::string(v.name).rfind(prefix, 0), 0u) << v.name << " should start " << prefix;
  }
  for (const auto& [l, t] : layout_traversal_pairs()) {
    const std::size_t k = choose_kernel_variant(
        info_for(static_cast<std::uint32_t>(l), static_cast<std::uint32_t>(t), OCT_FEATURE_ALL));
    EXPECT_TRUE(kernel_variants()[k].generic) << layout_name(l) << "/" << traversal_name(t);
  }
  // The exhaustive layout's variants serve every traversal name.
  for (Traversal t : all_traversals())
    EXPECT_STREQ(kernel_variants()[choose_kernel_variant(info_for(OCT_LAYOUT_EXHAUSTIVE,
                                                                  static_cast<std::uint32_t>(t),
                                                                  OCT_FEATURE_ALL))]
                     .name,
                 "exhaustive_bfs_generic");
}

TEST(KernelVariants, SmallestCoveringMaskElseGeneric) {
  for (const auto& [layout, traversal] : layout_traversal_pairs()) {
    const auto l = static_cast<std::uint32_t>(layout);
    const auto tr = static_cast<std::uint32_t>(traversal);
    const std::string p = std::string(layout_name(layout)) + "_" + traversal_name(traversal) + "_";
    auto pick = [&](std::uint32_t layout_id, std::uint32_t features) {
      const KernelVariant& v =
          kernel_variants()[choose_kernel_variant(info_for(layout_id, tr, features))];
      EXPECT_EQ(v.layout, layout_id);
      EXPECT_EQ(v.traversal, tr);
      EXPECT_TRUE(v.generic || (features & ~v.features) == 0u)
          << v.name << " does not cover " << features;
      return std::string(v.name);
    };
    EXPECT_EQ(pick(l, OCT_FEATURE_TRIANGLES), p + "tri");
    EXPECT_EQ(pick(l, OCT_FEATURE_TRIANGLES | OCT_FEATURE_SPECULAR), p + "tri");
    EXPECT_EQ(pick(l, OCT_FEATURE_SPHERES | OCT_FEATURE_SPECULAR), p + "sph");
    EXPECT_EQ(pick(l, OCT_FEATURE_TRIANGLES | OCT_FEATURE_SHADOWS), p + "tri");
    // Both effect masks cover a mixed scene with the same number of bits: the first listed wins.
    EXPECT_EQ(pick(l, OCT_FEATURE_TRIANGLES | OCT_FEATURE_SPHERES), p + "mirror");
    EXPECT_EQ(pick(l, OCT_FEATURE_TRIANGLES | OCT_FEATURE_REFLECTION), p + "mirror");
    EXPECT_EQ(pick(l, OCT_FEATURE_SPHERES | OCT_FEATURE_REFRACTION), p + "glass");
    EXPECT_EQ(pick(l, OCT_FEATURE_REFLECTION | OCT_FEATURE_REFRACTION), p + "generic");
    EXPECT_EQ(pick(l, OCT_FEATURE_ALL), p + "generic");
  }
}

TEST(KernelVariants, UnknownLayoutOrTraversalIsAnError) {
  EXPECT_THROW(choose_kernel_variant(info_for(OCT_LAYOUT_COUNT, OCT_TRAVERSAL_BFS, 1u)), Error);
  EXPECT_THROW(choose_kernel_variant(info_for(OCT_LAYOUT_LINEAR, OCT_TRAVERSAL_COUNT, 1u)), Error);
}

TEST(KernelVariants, ExactNameNamesTheKey) {
  EXPECT_EQ(exact_variant_name(info_for(OCT_LAYOUT_HASH, OCT_TRAVERSAL_BFS, 0x25u)),
            "hash_bfs_0x25");
}

}  // namespace
}  // namespace octrace
