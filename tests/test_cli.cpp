// The command line as a user meets it: renders write what they promise, bad input gets a clear
// message and a non-zero exit, and a failed command leaves no output file behind.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "octrace/image_io.h"
#include "octrace/octree_layout.h"
#include "test_support.h"

namespace octrace {
namespace {

using Result = test::CommandResult;
Result run(const std::string& args) { return test::run_octrace(args); }

TEST(Cli, RendersDefaultSceneWithStatsAndHits) {
  const auto dir = test::scratch_dir();
  const auto png = dir / "out.png", stats = dir / "stats.json", hits = dir / "hits.bin";
  const Result r = run("render --width 64 --height 48 --frames 2 -o " + png.string() +
                       " --stats-json " + stats.string() + " --hits " + hits.string());
  ASSERT_EQ(r.code, 0) << r.out;
  ASSERT_TRUE(std::filesystem::exists(png));
  std::ifstream f(png, std::ios::binary);
  char sig[8];
  f.read(sig, 8);
  EXPECT_EQ(std::string(sig + 1, 3), "PNG");
  const auto j = nlohmann::json::parse(std::ifstream(stats));
  for (const char* k : {"backend", "layout", "traversal", "width", "height", "build_ms",
                        "upload_ms", "frame_ms", "mrays", "hit_pixels", "rays", "octree"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j["width"], 64);
  // The build's two phases add up to build_ms (all three from one clock's readings).
  ASSERT_TRUE(j.contains("build"));
  EXPECT_NEAR(j["build"]["octree_ms"].get<double>() + j["build"]["layout_ms"].get<double>(),
              j["build_ms"].get<double>(), 1e-6);
  EXPECT_GE(j["build"]["threads"].get<int>(), 1);
  EXPECT_EQ(j["rays"]["primary"], 64 * 48);
  EXPECT_LE(j["frame_ms"]["min"].get<double>(), j["frame_ms"]["median"].get<double>());
  EXPECT_LE(j["frame_ms"]["median"].get<double>(), j["frame_ms"]["max"].get<double>());
  // The default scene calls for every effect: the names, and the mask they stand for.
  EXPECT_EQ(j["features"], nlohmann::json({"triangles", "spheres", "shadows", "reflection",
                                           "refraction", "specular"}));
  EXPECT_EQ(j["features_mask"], 63);
  std::uint32_t w = 0, h = 0;
  const auto hv = read_hits(hits.string(), &w, &h);
  EXPECT_EQ(w, 64u);
  EXPECT_EQ(h, 48u);
  std::size_t hit_count = 0;
  for (const auto& x : hv) hit_count += x.prim >= 0;
  EXPECT_EQ(hit_count, j["hit_pixels"].get<std::size_t>());
}

TEST(Cli, TraceWritesOneHitPerRay) {
  const auto dir = test::scratch_dir();
  const auto rays = dir / "rays.bin", hits = dir / "hits.bin";
  std::vector<OctRay> rs = {OctRay{float4{0, 0, 5, 0}, float4{0, 0, -1, INFINITY}},
                            OctRay{float4{0, 0, 5, 0}, float4{0, 1, 0, INFINITY}}};
  write_rays(rays.string(), rs);
  const Result r =
      run("trace builtin:sphere:2 --rays " + rays.string() + " --hits " + hits.string());
  ASSERT_EQ(r.code, 0) << r.out;
  std::uint32_t w = 0, h = 0;
  const auto hv = read_hits(hits.string(), &w, &h);
  ASSERT_EQ(hv.size(), 2u);
  EXPECT_EQ(w, 2u);
  EXPECT_EQ(h, 1u);
  EXPECT_GE(hv[0].prim, 0);
  EXPECT_NEAR(hv[0].t, 4.0f, 0.05f);  // unit icosphere: the surface is within 1.5% of radius 1
  EXPECT_EQ(hv[1].prim, -1);
}

TEST(Cli, FeaturesAndNormalsOptions) {
  const auto dir = test::scratch_dir();
  const auto png = dir / "out.png", stats = dir / "stats.json";
  const std::string out =
      " --width 16 --height 16 -o " + png.string() + " --stats-json " + stats.string();
  Result r = run("render builtin:room --features shadows,triangles" + out);
  ASSERT_EQ(r.code, 0) << r.out;
  auto j = nlohmann::json::parse(std::ifstream(stats));
  EXPECT_EQ(j["features"], nlohmann::json({"triangles", "shadows"}));
  EXPECT_EQ(j["features_mask"], 5);
  r = run("render builtin:room --features auto" + out);
  ASSERT_EQ(r.code, 0) << r.out;
  j = nlohmann::json::parse(std::ifstream(stats));
  EXPECT_EQ(j["features"], nlohmann::json({"triangles", "shadows", "specular"}));
  r = run("render builtin:room --features all" + out);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(nlohmann::json::parse(std::ifstream(stats))["features_mask"], 63);
  for (const char* mode : {"file", "computed", "flat"}) {
    r = run(std::string("render builtin:sphere:1 --normals ") + mode + out);
    EXPECT_EQ(r.code, 0) << mode << ": " << r.out;
  }
  const auto rays = dir / "rays.bin", hits = dir / "hits.bin";
  write_rays(rays.string(), {OctRay{float4{0, 0, 5, 0}, float4{0, 0, -1, INFINITY}}});
  r = run("trace builtin:sphere:1 --features triangles --normals flat --rays " + rays.string() +
          " --hits " + hits.string());
  EXPECT_EQ(r.code, 0) << r.out;
}

struct BadCase {
  const char* args;
  const char* must_mention;
};

class CliBadInput : public testing::TestWithParam<BadCase> {};

TEST_P(CliBadInput, FailsClearlyAndWritesNothing) {
  const auto dir = test::scratch_dir();
  const auto png = dir / "never.png";
  const Result r = run(std::string(GetParam().args) + " -o " + png.string());
  EXPECT_NE(r.code, 0) << r.out;
  EXPECT_NE(r.out.find(GetParam().must_mention), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(png));
}

INSTANTIATE_TEST_SUITE_P(
    Cases, CliBadInput,
    testing::Values(
        BadCase{"render /nonexistent/scene.obj", "/nonexistent/scene.obj"},
        BadCase{"render scene.xyz", "scene.xyz"},
        BadCase{"render --layout octagon builtin:room", "--layout"},
        BadCase{"render --traversal dfs builtin:room", "--traversal"},
        BadCase{"render --layout sparse --traversal bfs builtin:room", "--traversal"},
        BadCase{"render --layout sparse --max-prims-per-leaf 1 --max-layout-mb 0.01 "
                "builtin:points:4000",
                "the sparse layout"},
        BadCase{"render --backend quantum builtin:room", "--backend"},
        BadCase{"render --width 0 builtin:room", "--width"},
        BadCase{"render --fov 200 builtin:room", "--fov"},
        BadCase{"render --max-depth 40 builtin:room", "--max-depth"},
        BadCase{"render --max-prims-per-leaf 0 builtin:room", "--max-prims-per-leaf"},
        BadCase{"render --eye 0,0,0 --target 0,0,0 builtin:room", "--eye"},
        BadCase{"render --frames 0 builtin:room", "--frames"},
        BadCase{
            "render --layout linear --max-prims-per-leaf 1 --max-layout-mb 1 builtin:points:4000",
            "MiB"},
        BadCase{"render --eye 1,2 builtin:room", "--eye"},
        BadCase{"render --up 0,nan,0 builtin:room", "--up"},
        BadCase{"render builtin:points:0", "points"},
        BadCase{"render --features bogus builtin:room", "--features: unknown feature 'bogus'"},
        BadCase{"render --features triangles builtin:default", "'spheres'"},
        BadCase{"render --features , builtin:room", "--features"},
        BadCase{"render --normals smooth builtin:room", "--normals: 'smooth'"},
        BadCase{"render --triangle fast builtin:room", "--triangle: 'fast'"},
        BadCase{"render --sphere exact builtin:room", "--sphere: 'exact'"},
        BadCase{"render --box tight builtin:room", "--box: 'tight'"},
        BadCase{"render --offset epsilon:-1 builtin:room", "--offset"},
        BadCase{"render --offset epsilon:nan builtin:room", "--offset"},
        BadCase{"render --offset fixed builtin:room", "--offset"},
        BadCase{"render --spp 0 builtin:room", "--spp"},
        BadCase{"render --spp 1025 builtin:room", "--spp"}));

// The accuracy knobs reach the run and --stats-json reports what was used.
TEST(Cli, AccuracyKnobsAreReported) {
  const auto dir = test::scratch_dir();
  const auto png = dir / "out.png", stats = dir / "stats.json";
  const std::string out =
      " --width 16 --height 16 -o " + png.string() + " --stats-json " + stats.string();
  Result r = run("render builtin:room" + out);
  ASSERT_EQ(r.code, 0) << r.out;
  auto j = nlohmann::json::parse(std::ifstream(stats));
  EXPECT_EQ(j["accuracy"], nlohmann::json({{"triangle", "watertight"},
                                           {"sphere", "robust"},
                                           {"box", "robust"},
                                           {"offset", "error-bound"},
                                           {"spp", 1}}));
  r =
      run("render builtin:room --triangle mt --sphere quadratic --box plain --offset epsilon:0.25 "
          "--spp 4" +
          out);
  ASSERT_EQ(r.code, 0) << r.out;
  j = nlohmann::json::parse(std::ifstream(stats));
  EXPECT_EQ(j["accuracy"], nlohmann::json({{"triangle", "mt"},
                                           {"sphere", "quadratic"},
                                           {"box", "plain"},
                                           {"offset", "epsilon:0.25"},
                                           {"spp", 4}}));
  EXPECT_EQ(j["rays"]["primary"], 4 * 16 * 16);
  // The mask the kernel ran with carries the three knob bits beside the room's effects.
  EXPECT_EQ(j["features_mask"].get<std::uint32_t>() & 0x1c0u, 0x1c0u);
  r = run("check builtin:room --width 16 --height 16 --triangle mt --spp 2");
  EXPECT_EQ(r.code, 0) << r.out;
  r = run("check builtin:room --width 16 --height 16 --triangle fast");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.out.find("--triangle"), std::string::npos) << r.out;
}

TEST(Cli, MissingBackendIsReportedNotCrashed) {
  // CUDA without a GPU (CI) or not compiled in: either way a clear message and a non-zero exit.
  const Result info = run("info");
  ASSERT_EQ(info.code, 0) << info.out;
  if (info.out.find("cuda    usable") != std::string::npos)
    GTEST_SKIP() << "a CUDA device is present";
  const auto dir = test::scratch_dir();
  const Result r = run("render --backend cuda builtin:room -o " + (dir / "x.png").string());
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.out.find("cuda"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(dir / "x.png"));
}

TEST(Cli, InfoListsEveryLayoutAndTraversal) {
  const Result info = run("info");
  ASSERT_EQ(info.code, 0) << info.out;
  for (Layout l : all_layouts())
    EXPECT_NE(info.out.find(std::string(" ") + layout_name(l)), std::string::npos) << info.out;
  for (Traversal t : all_traversals())
    EXPECT_NE(info.out.find(std::string(" ") + traversal_name(t)), std::string::npos) << info.out;
  EXPECT_NE(info.out.find(" sparse:ordered"), std::string::npos) << info.out;
}

TEST(Cli, SceneWithoutPrimitivesIsAnError) {
  const auto obj = test::write_scratch("empty.obj", "# nothing\nv 0 0 0\nv 1 0 0\n");
  const auto png = test::scratch_dir() / "never.png";
  const Result r = run("render " + obj.string() + " -o " + png.string());
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.out.find(obj.string()), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("no triangles or points"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(png));
}

TEST(Cli, MalformedRaysFileNamesTheFileAndOffset) {
  const auto bad =
      test::write_scratch("bad.rays", std::string("OCTRAYS1\x05\0\0\0\0\0\0\0", 16) + "short");
  const auto hits = test::scratch_dir() / "hits.bin";
  const Result r = run("trace builtin:room --rays " + bad.string() + " --hits " + hits.string());
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.out.find(bad.string()), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("byte"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(hits));
}

}  // namespace
}  // namespace octrace

namespace octrace {
namespace {

// A specialised variant chosen because it covers the scene's mask must not switch on an effect
// the mask leaves off: the lit sphere traces shadow rays by default and none with --features
// triangles, through the same compiled variant (sparse_ordered_tri, whose mask has shadows).
TEST(Cli, FeaturesLeftOffStayOffInASpecialisedVariant) {
  const auto dir = test::scratch_dir();
  auto stats_of = [&](const std::string& extra) {
    const auto stats = dir / "s.json";
    const Result r = run("render builtin:sphere:2 --backend tbb --width 32 --height 32 -o " +
                         (dir / "s.png").string() + " --stats-json " + stats.string() + extra);
    EXPECT_EQ(r.code, 0) << r.out;
    return nlohmann::json::parse(std::ifstream(stats));
  };
  const auto lit = stats_of("");
  const auto plain = stats_of(" --features triangles");
  EXPECT_GT(lit["rays"]["shadow"].get<int>(), 0);
  EXPECT_EQ(plain["rays"]["shadow"].get<int>(), 0);
  EXPECT_EQ(plain["kernel_variant"], lit["kernel_variant"]);
  EXPECT_EQ(plain["kernel_variant"], "sparse_ordered_tri");
}

}  // namespace
}  // namespace octrace
