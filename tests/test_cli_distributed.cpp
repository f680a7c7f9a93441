// `octrace render` split over ranks (docs/distributed.md): under `mpirun -np 2` (and 3) the image,
// the hits file and the frames of a camera path are byte for byte the one-process render's, the
// statistics say how the pixels were shared, and a rank given other options, or one whose backend
// is unavailable, ends the whole job with a message instead of leaving it waiting. Without
// mpirun, --frames-from renders the sequence in one process the same way. In a build without MPI
// a launch by mpirun with several ranks is refused. The MPI tests skip, with the reason, where
// octrace was built without MPI.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "test_support.h"

namespace octrace {
namespace {

namespace fs = std::filesystem;
using Result = test::CommandResult;

#ifndef OCTRACE_HAVE_MPI
#define OCTRACE_HAVE_MPI 0
#endif
#ifndef OCTRACE_MPIEXEC
#define OCTRACE_MPIEXEC ""
#endif

// mpirun with n ranks of the octrace binary; root may run it only when allowed, and the CI
// machine has 2 cores, so 3 ranks oversubscribe it.
std::string mpirun(int n) {
  return std::string("timeout 300 ") + OCTRACE_MPIEXEC +
         " --allow-run-as-root --oversubscribe --mca btl self,vader -np " + std::to_string(n);
}

nlohmann::json read_json(const fs::path& p) { return nlohmann::json::parse(test::slurp(p)); }

const char* const kView = "builtin:default --width 72 --height 45 --spp 2";

std::string camera_path() {
  return test::write_scratch("path.json", R"({"frames": [
    {"eye": [0, 1, 4], "target": [0, 0.8, 0]},
    {"eye": [1.5, 1.2, 3.5], "target": [0, 0.7, 0], "fov": 55, "comment": "second"},
    {"eye": [-2, 1.5, 3], "target": [0, 0.8, 0], "up": [0, 1, 0.1]}
  ]})")
      .string();
}

// The one-process render of each camera of camera_path(), as plain renders.
std::vector<std::string> single_frames(const fs::path& dir) {
  const char* const cams[] = {"--eye 0,1,4 --target 0,0.8,0",
                              "--eye 1.5,1.2,3.5 --target 0,0.7,0 --fov 55",
                              "--eye -2,1.5,3 --target 0,0.8,0 --up 0,1,0.1"};
  std::vector<std::string> out;
  for (int i = 0; i < 3; ++i) {
    const fs::path p = dir / ("single" + std::to_string(i) + ".png");
    const Result r =
        test::run_octrace(std::string("render ") + kView + " " + cams[i] + " -o " + p.string());
    EXPECT_EQ(r.code, 0) << r.out;
    out.push_back(test::slurp(p));
  }
  return out;
}

TEST(CliDistributed, FramesFromRendersTheSequenceInOneProcess) {
  const fs::path dir = test::scratch_dir();
  const std::vector<std::string> expect = single_frames(dir);
  for (const char* rows : {"", " --band-rows 1", " --band-rows 7", " --band-rows 1000"}) {
    const Result r = test::run_octrace(std::string("render ") + kView + " --frames-from " +
                                       camera_path() + " -o " + (dir / "f%04d.png").string() +
                                       " --stats-json " + (dir / "seq.json").string() + rows);
    ASSERT_EQ(r.code, 0) << r.out;
    for (int i = 0; i < 3; ++i)
      EXPECT_TRUE(test::slurp(dir / ("f000" + std::to_string(i) + ".png")) ==
                  expect[static_cast<std::size_t>(i)])
          << "frame " << i << " with" << rows;
    const nlohmann::json j = read_json(dir / "seq.json");
    EXPECT_EQ(j["ranks"], 1);
    EXPECT_EQ(j["frames"], 3);
    EXPECT_EQ(j["rank_pixels"][0].get<std::uint64_t>(), 72u * 45u * 3u);
  }
  EXPECT_FALSE(fs::exists(dir / "f0003.png"));
}

TEST(CliDistributed, InfoSaysWhetherMpiWasBuilt) {
  const Result r = test::run_octrace("info");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find(OCTRACE_HAVE_MPI ? "MPI rendering (octrace render under mpirun, "
                                          "docs/distributed.md): built, "
                                        : "MPI rendering (octrace render under mpirun, "
                                          "docs/distributed.md): not built"),
            std::string::npos)
      << r.out;
}

TEST(CliDistributed, BadSequenceOptionsAreRefused) {
  const fs::path dir = test::scratch_dir();
  const std::string base = std::string("render ") + kView + " --frames-from ";
  auto expect_error = [&](const std::string& args, const std::string& words) {
    const Result r = test::run_octrace(args);
    EXPECT_NE(r.code, 0) << args << "\n" << r.out;
    EXPECT_NE(r.out.find(words), std::string::npos) << args << "\n" << r.out;
  };
  expect_error(base + camera_path() + " -o " + (dir / "f.png").string(), "-o");
  expect_error(base + camera_path() + " -o " + (dir / "f%d%d.png").string(), "-o");
  expect_error(base + camera_path() + " -o " + (dir / "f%d.png").string() + " --frames 2",
               "--frames");
  expect_error(base + camera_path() + " -o " + (dir / "f%d.png").string() + " --band-rows 0",
               "--band-rows");
  expect_error(std::string("render ") + kView + " --band-rows 4 -o " + (dir / "x.png").string(),
               "--band-rows");
  expect_error(
      std::string("render ") + kView + " --dedicated-coordinator -o " + (dir / "x.png").string(),
      "--dedicated-coordinator");
  const std::string broken = test::write_scratch("broken.json",
                                                 "{\"frames\": [\n  {\"eye\": [0, "
                                                 "1, 4],\n   \"target\": [0, 0\n")
                                 .string();
  expect_error(base + broken + " -o " + (dir / "f%d.png").string(), broken + ":3");
  const std::string no_target =
      test::write_scratch("no_target.json", R"({"frames": [{"eye": [0, 1, 4], "target": [0, 0, 0]},
        {"eye": [0, 1, 4]}]})")
          .string();
  expect_error(base + no_target + " -o " + (dir / "f%d.png").string(), "frames[1]");
  const std::string nan =
      test::write_scratch("nan.json",
                          R"({"frames": [{"eye": [0, 1, 4], "target": [0, 1e999, 0]}]})")
          .string();
  expect_error(base + nan + " -o " + (dir / "f%d.png").string(), nan);
  expect_error(base + camera_path() + " -o " + (dir / "no/such/f%d.png").string(), "-o");
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().extension(), ".json") << "a failed run wrote " << e.path();
}

#if OCTRACE_HAVE_MPI
TEST(CliDistributed, TwoRanksGiveTheOneProcessImageAndHits) {
  const fs::path dir = test::scratch_dir();
  const std::string one = "render " + std::string(kView) + " -o " + (dir / "one.png").string() +
                          " --hits " + (dir / "one.hits").string() + " --stats-json " +
                          (dir / "one.json").string();
  ASSERT_EQ(test::run_octrace(one).code, 0);
  for (const char* rows : {"", " --band-rows 5", " --dedicated-coordinator"}) {
    const Result r = test::run_octrace(
        "render " + std::string(kView) + " -o " + (dir / "two.png").string() + " --hits " +
            (dir / "two.hits").string() + " --stats-json " + (dir / "two.json").string() + rows,
        mpirun(2));
    ASSERT_EQ(r.code, 0) << r.out;
    EXPECT_TRUE(test::slurp(dir / "two.png") == test::slurp(dir / "one.png")) << rows;
    EXPECT_TRUE(test::slurp(dir / "two.hits") == test::slurp(dir / "one.hits")) << rows;
    const nlohmann::json j = read_json(dir / "two.json");
    EXPECT_EQ(j["ranks"], 2);
    ASSERT_EQ(j["rank_pixels"].size(), 2u);
    EXPECT_EQ(j["rank_pixels"][0].get<std::uint64_t>() + j["rank_pixels"][1].get<std::uint64_t>(),
              72u * 45u);
    EXPECT_EQ(j["rank_comm_ms"].size(), 2u);
    EXPECT_EQ(j["rank_render_ms"].size(), 2u);
    EXPECT_EQ(j["rank_backends"][1], "tbb");
    if (std::string(rows) == " --dedicated-coordinator")
      EXPECT_EQ(j["rank_pixels"][0], 0u) << "rank 0 was to render nothing";
    // The counts are the one-process run's, gathered from the bands' counts.
    const nlohmann::json o = read_json(dir / "one.json");
    for (const char* k : {"hit_pixels", "rays", "nodes_visited_per_ray", "prims_tested_per_ray",
                          "queue_overflows", "accuracy", "width", "height"})
      EXPECT_EQ(j[k], o[k]) << k << rows;
  }
}

TEST(CliDistributed, ThreeRanksSplitASequenceIntoTheSameFrames) {
  const fs::path dir = test::scratch_dir();
  const std::vector<std::string> expect = single_frames(dir);
  const Result r = test::run_octrace(
      std::string("render ") + kView + " --frames-from " + camera_path() + " --band-rows 4 -o " +
          (dir / "m%d.png").string() + " --stats-json " + (dir / "m.json").string(),
      mpirun(3));
  ASSERT_EQ(r.code, 0) << r.out;
  for (int i = 0; i < 3; ++i)
    EXPECT_TRUE(test::slurp(dir / ("m" + std::to_string(i) + ".png")) ==
                expect[static_cast<std::size_t>(i)])
        << "frame " << i;
  const nlohmann::json j = read_json(dir / "m.json");
  EXPECT_EQ(j["ranks"], 3);
  std::uint64_t sum = 0;
  for (const auto& p : j["rank_pixels"]) sum += p.get<std::uint64_t>();
  EXPECT_EQ(sum, 72u * 45u * 3u);
}

TEST(CliDistributed, ARankWithOtherOptionsOrNoBackendEndsTheJob) {
  const fs::path dir = test::scratch_dir();
  const std::string png = (dir / "never.png").string();
  const std::string a = "render " + std::string(kView) + " -o " + png;
  // MPMD: rank 1 runs its own command line.
  const std::string two = std::string("timeout 120 ") + OCTRACE_MPIEXEC +
                          " --allow-run-as-root --oversubscribe -np 1 " + test::octrace_exe() +
                          " " + a + " : -np 1 " + test::octrace_exe() + " ";
  const int other =
      std::system((two + a + " --max-bounces 2 > " + (dir / "o.txt").string() + " 2>&1").c_str());
  EXPECT_NE(other, 0);
  EXPECT_NE(test::slurp(dir / "o.txt").find("other options than rank 0"), std::string::npos)
      << test::slurp(dir / "o.txt");
  const int cuda = std::system(
      (two + a + " --backend nonesuch > " + (dir / "c.txt").string() + " 2>&1").c_str());
  EXPECT_NE(cuda, 0);
  EXPECT_NE(test::slurp(dir / "c.txt").find("rank 1 of 2"), std::string::npos)
      << test::slurp(dir / "c.txt");
  EXPECT_NE(test::slurp(dir / "c.txt").find("--backend"), std::string::npos)
      << test::slurp(dir / "c.txt");
  EXPECT_FALSE(fs::exists(png));
}
#else
TEST(CliDistributed, ABuildWithoutMpiRefusesSeveralRanks) {
  const fs::path png = test::scratch_dir() / "never.png";
  const Result r = test::run_octrace(std::string("render ") + kView + " -o " + png.string(),
                                     "env OMPI_COMM_WORLD_SIZE=2 OMPI_COMM_WORLD_RANK=0");
  EXPECT_NE(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("built without MPI"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(png));
}

TEST(CliDistributed, TwoRanksGiveTheOneProcessImageAndHits) {
  GTEST_SKIP() << "octrace was built without MPI (libopenmpi-dev not found at configure time)";
}
#endif

}  // namespace
}  // namespace octrace
