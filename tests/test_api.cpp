// The library API (octrace/octrace.h) against the pipeline it wraps: Renderer::trace and render
// give the hits that prepare_run + create_backend + Backend::trace/render give for the same
// settings, stats_json carries the build's counters, and errors have the types and messages the
// CLI prints (tests/python checks the Python module against the tool).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>
#include <utility>

#include "backend_or_skip.h"
#include "octrace/octrace.h"
#include "octrace/pipeline.h"
#include "octrace/prepared_scene.h"
#include "octrace/registry.h"
#include "octrace/scenes.h"
#include "test_support.h"

namespace octrace {
namespace {

TEST(Api, TraceMatchesTheBackendOnThePreparedScene) {
  const Scene scene = load_scene("builtin:sphere:2");
  const std::vector<OctRay> rays = test::probe_rays(scene, 2000, 11);
  for (const char* layout : {"sparse", "hash", "exhaustive"}) {
    SCOPED_TRACE(layout);
    PipelineOptions po;
    po.layout = parse_layout(layout);
    po.traversal = po.layout == Layout::Hash ? Traversal::Bfs : Traversal::Ordered;
    auto backend = create_backend("tbb");
    auto ds = backend->upload(prepare_run(scene, po).prepared);
    std::vector<OctHit> expected;
    backend->trace(*ds, rays, expected);

    api::Settings s;
    s.layout = layout;
    s.traversal = traversal_name(po.traversal);
    api::Renderer r(api::Scene::load("builtin:sphere:2"), s);
    std::vector<api::Ray> mine;
    for (const OctRay& x : rays)
      mine.push_back({{x.org_tmin.x, x.org_tmin.y, x.org_tmin.z},
                      {x.dir_tmax.x, x.dir_tmax.y, x.dir_tmax.z},
                      x.org_tmin.w,
                      x.dir_tmax.w});
    const std::vector<api::Hit> got = r.trace(mine);
    ASSERT_EQ(got.size(), expected.size());
    std::size_t hits = 0;
    for (std::size_t i = 0; i < got.size(); ++i) {
      ASSERT_EQ(got[i].prim, expected[i].prim) << "ray " << i;
      ASSERT_EQ(std::memcmp(&got[i].t, &expected[i].t, sizeof(float)), 0) << "ray " << i;
      hits += got[i].prim >= 0;
    }
    EXPECT_GT(hits, 100u);
  }
}

TEST(Api, RenderMatchesTheBackendAndFillsStats) {
  const Scene scene = load_scene("builtin:room");
  auto backend = create_backend("tbb");
  auto ds = backend->upload(prepare_run(scene, PipelineOptions{}).prepared);
  FrameParams f = make_frame(*scene.camera, scene.lights, scene.background, 24, 16);
  std::vector<OctPixel> expected;
  backend->render(*ds, f, expected);

  api::Renderer r(api::Scene::load("builtin:room"));
  api::View v;
  v.width = 24;
  v.height = 16;
  const api::Image img = r.render(v);
  ASSERT_EQ(img.rgb.size(), 24u * 16u * 3u);
  ASSERT_EQ(img.hits.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    ASSERT_EQ(img.hits[i].prim, expected[i].hit.prim) << "pixel " << i;
    ASSERT_EQ(img.rgb[3 * i], expected[i].color.x) << "pixel " << i;
    ASSERT_EQ(img.rgb[3 * i + 2], expected[i].color.z) << "pixel " << i;
  }
  const nlohmann::json j = nlohmann::json::parse(r.stats_json());
  EXPECT_EQ(j.at("width"), 24);
  EXPECT_EQ(j.at("primitives"), scene.prim_count());
  EXPECT_EQ(j.at("layout"), "sparse");
  EXPECT_EQ(j.at("rays").at("primary"), 24u * 16u);
}

// Backend::adopt (which Renderer uses) renders what upload of a copy renders, and leaves the
// caller's info and layout_stats as they were, whether the backend takes the buffers (TBB) or
// copies them (the default).
class AdoptOn : public ::testing::TestWithParam<const char*> {};

TEST_P(AdoptOn, RendersAsUploadAndKeepsInfoAndStats) {
  std::unique_ptr<Backend> backend;
  OCT_BACKEND_OR_SKIP(backend, GetParam());
  const Scene scene = load_scene("builtin:room");
  PreparedScene kept = prepare_run(scene, PipelineOptions{}).prepared;
  PreparedScene given = kept;
  const FrameParams f = make_frame(*scene.camera, scene.lights, scene.background, 32, 24);
  std::vector<OctPixel> want, got;
  auto copied = backend->upload(kept);
  backend->render(*copied, f, want);
  auto adopted = backend->adopt(std::move(given));
  backend->render(*adopted, f, got);
  ASSERT_EQ(got.size(), want.size());
  EXPECT_EQ(std::memcmp(got.data(), want.data(), want.size() * sizeof(OctPixel)), 0);
  EXPECT_EQ(std::memcmp(&given.info, &kept.info, sizeof(OctSceneInfo)), 0);
  EXPECT_EQ(given.layout_stats.bytes, kept.layout_stats.bytes);
  EXPECT_EQ(given.layout_stats.nodes, kept.layout_stats.nodes);
  if (std::string(GetParam()) == "tbb") EXPECT_TRUE(given.sparse_nodes.empty()) << "not taken";
}

INSTANTIATE_TEST_SUITE_P(Backends, AdoptOn, ::testing::Values("tbb", "opencl", "cuda"),
                         [](const auto& i) { return std::string(i.param); });

// View::first_row / row_count: a band is exactly those rows of the whole image, and one outside
// the image is an OptionError before anything renders.
TEST(Api, BandsOfRowsTileTheImage) {
  api::Renderer r(api::Scene::load("builtin:default"));
  api::View v;
  v.width = 40;
  v.height = 23;
  v.spp = 2;
  const api::Image whole = r.render(v);
  ASSERT_EQ(whole.height, 23u);
  for (const auto [first, count] : {std::pair{0u, 5u}, {5u, 0u}, {22u, 1u}, {7u, 9u}}) {
    v.first_row = first;
    v.row_count = count;
    const api::Image band = r.render(v);
    const unsigned rows = count ? count : 23u - first;
    ASSERT_EQ(band.height, rows);
    EXPECT_EQ(band.first_row, first);
    ASSERT_EQ(band.rgb.size(), 40u * rows * 3u);
    EXPECT_EQ(std::memcmp(band.rgb.data(), whole.rgb.data() + std::size_t{first} * 40 * 3,
                          band.rgb.size() * sizeof(float)),
              0)
        << "rows from " << first;
    for (std::size_t i = 0; i < band.hits.size(); ++i)
      ASSERT_EQ(band.hits[i].prim, whole.hits[first * 40 + i].prim);
    EXPECT_EQ(nlohmann::json::parse(r.stats_json()).at("rows").at("count"), rows);
  }
  for (const auto [first, count] : {std::pair{23u, 0u}, {20u, 4u}, {0u, 24u}}) {
    v.first_row = first;
    v.row_count = count;
    EXPECT_THROW(r.render(v), OptionError) << first << "+" << count;
    EXPECT_THROW(api::check_view(api::Scene::load("builtin:room"), v), OptionError);
  }
}

TEST(Api, ErrorsHaveTheCliTypesAndMessages) {
  const api::Scene s = api::Scene::load("builtin:sphere:1");
  api::Settings bad;
  bad.layout = "sideways";
  try {
    api::Renderer r(s, bad);
    FAIL() << "an unknown layout was accepted";
  } catch (const OptionError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("--layout: unknown layout 'sideways'", 0), 0u)
        << e.what();
  }
  EXPECT_THROW(api::Scene::load("builtin:nothing"), InputError);
  EXPECT_THROW(api::Scene::load("builtin:sphere:1", "smooth"), OptionError);
  api::Renderer r(s);
  std::vector<api::Ray> rays = {{{0, 0, 4}, {0, 0, -1}, 0.0f, INFINITY},
                                {{0, 0, 4}, {0, NAN, -1}, 0.0f, INFINITY}};
  try {
    r.trace(rays);
    FAIL() << "a NaN ray was traced";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "rays: ray 1 has a NaN or infinite value");
  }
  api::View v;
  v.spp = 0;
  EXPECT_THROW(r.render(v), OptionError);
}

}  // namespace
}  // namespace octrace
