// The row-band entry (OctFrame.first_row / row_count) that the distributed render splits images
// with: on every usable backend, every band of a frame, from one row to the whole image and at
// odd offsets, is bit for bit those rows of the whole frame's render (the camera maps the image
// row, not the buffer row), through every layout and traversal, with shading, reflection and
// several samples per pixel; and a band that leaves the image is refused before any kernel runs.
#include <gtest/gtest.h>

#include <cstring>

#include "backend_or_skip.h"
#include "octrace/accuracy.h"
#include "octrace/error.h"
#include "octrace/pipeline.h"
#include "octrace/registry.h"
#include "octrace/scenes.h"
#include "test_support.h"

namespace octrace {
namespace {

class Bands : public testing::TestWithParam<test::BackendPairing> {
 protected:
  void SetUp() override { OCT_BACKEND_OR_SKIP(backend_, std::get<0>(GetParam())); }
  std::unique_ptr<Backend> backend_;
};

bool same_pixels(const OctPixel* a, const OctPixel* b, std::size_t n) {
  return std::memcmp(a, b, n * sizeof(OctPixel)) == 0;
}

TEST_P(Bands, EveryBandIsThoseRowsOfTheWholeFrame) {
  const Scene scene = make_default_scene();
  PipelineOptions o;
  o.layout = std::get<1>(GetParam());
  o.traversal = std::get<2>(GetParam());
  o.octree.max_depth = 5;
  const PreparedRun run = prepare_run(scene, o);
  auto ds = backend_->upload(run.prepared);
  const std::uint32_t w = 37, h = 29;
  FrameParams frame = make_frame(scene.camera.value(), scene.lights, scene.background, w, h);
  apply_frame_accuracy(frame.frame, OffsetOptions{}, 4);
  std::vector<OctPixel> whole, band;
  backend_->render(*ds, frame, whole);
  ASSERT_EQ(whole.size(), std::size_t{w} * h);
  std::uint64_t hits = 0;
  for (const OctPixel& p : whole) hits += p.hit.prim >= 0;
  ASSERT_GT(hits, whole.size() / 2) << "the frame should show the scene, not the background";
  const std::uint32_t cases[][2] = {{0, 1}, {0, h}, {h - 1, 1}, {3, 8}, {5, 13}, {16, 13}, {1, 27}};
  for (const auto& c : cases) {
    backend_->render(*ds, frame_band(frame, c[0], c[1]), band);
    ASSERT_EQ(band.size(), std::size_t{w} * c[1]) << "rows " << c[0] << "+" << c[1];
    EXPECT_TRUE(same_pixels(band.data(), whole.data() + std::size_t{c[0]} * w, band.size()))
        << "rows " << c[0] << " to " << c[0] + c[1] - 1 << " differ from the whole frame's";
  }
  // Bands of 8 rows tiled over the image give the image.
  std::vector<OctPixel> tiled(whole.size());
  for (std::uint32_t y = 0; y < h; y += 8) {
    const std::uint32_t n = std::min(8u, h - y);
    backend_->render(*ds, frame_band(frame, y, n), band);
    std::copy(band.begin(), band.end(), tiled.begin() + std::ptrdiff_t{y} * w);
  }
  EXPECT_TRUE(same_pixels(tiled.data(), whole.data(), whole.size()));
}

TEST_P(Bands, ABandOutsideTheImageIsRefused) {
  const Scene scene = make_subdivided_sphere(1);
  PipelineOptions o;
  o.layout = std::get<1>(GetParam());
  o.traversal = std::get<2>(GetParam());
  const PreparedRun run = prepare_run(scene, o);
  auto ds = backend_->upload(run.prepared);
  const FrameParams frame = make_frame(Camera{}, {}, glm::vec3(0), 16, 10);
  EXPECT_THROW((void)frame_band(frame, 8, 3), Error);
  EXPECT_THROW((void)frame_band(frame, 10, 1), Error);
  EXPECT_THROW((void)frame_band(frame, 0, 0), Error);
  // The backend checks a band too, whoever built the frame.
  FrameParams bad = frame;
  bad.frame.first_row = 9;
  bad.frame.row_count = 2;
  std::vector<OctPixel> px;
  EXPECT_THROW(backend_->render(*ds, bad, px), Error);
  bad.frame.first_row = 0xffffffffu;
  bad.frame.row_count = 2;
  EXPECT_THROW(backend_->render(*ds, bad, px), Error);
}

INSTANTIATE_TEST_SUITE_P(AllBackends, Bands, testing::ValuesIn(test::every_backend_pairing()),
                         test::backend_pairing_name);

}  // namespace
}  // namespace octrace
