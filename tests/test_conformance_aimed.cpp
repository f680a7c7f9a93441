// Watertightness on every backend x layout x traversal: rays aimed exactly at the vertices and edge
// midpoints of closed meshes (core/include/octrace/aimed_rays.h), in place and far from the origin,
// from an eye point, from many directions around each target, and along the coordinate axes
// (exact-zero edge functions). Every such ray enters the surface at its target, so a miss is a
// crack: each test asserts zero misses and zero Mismatches (cracks included) from judge_hit, and
// prints the counts per ray set. Ties are expected here, many of them: the kernel and the reference
// pick different neighbours of the edge or vertex the ray passes within rounding of. The same rays
// through the Moller-Trumbore setting (--triangle mt) are not judged but counted: its misses, each
// a crack, are printed and recorded per ray set (<set>_mt_misses), the failure rate of the knob.
#include <gtest/gtest.h>
#include <tbb/parallel_for.h>

#include <cstdio>
#include <functional>
#include <memory>

#include "backend_or_skip.h"
#include "octrace/aimed_rays.h"
#include "octrace/pipeline.h"
#include "octrace/reference.h"
#include "octrace/registry.h"
#include "octrace/scenes.h"
#include "test_support.h"

namespace octrace {
namespace {

struct AimCase {
  std::string name;
  std::function<Scene()> make;  // empty scene when a model file is absent
  glm::dvec3 offset;
  int max_depth, max_prims;
  std::size_t max_targets;  // targets are thinned evenly to about this many
};

Scene model_or_empty(const std::string& file) {
  auto p = test::model_path(file);
  return p.empty() ? Scene{} : load_scene(p.string());
}

// Far away: the offset, with the eye moved too. The octree is not yet translation-invariant
// (a small mesh far from the origin gets a much larger tree, issue 10), so the far case is the unit
// sphere, whose tree at depth 6 is still small there; the 0.2-unit horse stays in place.
const glm::dvec3 kFar(1e4, -3e3, 7e3);

const std::vector<AimCase>& aim_cases() {
  static const std::vector<AimCase> cases = {
      {"sphere3", [] { return load_scene("builtin:sphere:3"); }, glm::dvec3(0.0), 6, 8, 0},
      {"sphere3_far", [] { return load_scene("builtin:sphere:3"); }, kFar, 6, 8, 0},
      {"boxes", [] { return load_scene("builtin:boxes"); }, glm::dvec3(0.0), 5, 4, 0},
      // The horse is closed and manifold (../shared/models/README.md); 97k triangles make the
      // brute-force reference the cost, so a sample of its 193k targets.
      {"horse", [] { return model_or_empty("horse.ply"); }, glm::dvec3(0.0), 7, 8, 150},
  };
  return cases;
}

const char* const kSetNames[] = {"eye", "around", "axes"};

struct AimFixture {
  Scene scene;
  AimTargets targets;
  std::vector<OctRay> rays;
  std::vector<int> set;  // index into kSetNames, per ray
  std::vector<RefHit> exact;
};

AimTargets thinned(const AimTargets& all, std::size_t want) {
  if (want == 0 || all.targets.size() <= want) return all;
  AimTargets t = all;
  t.targets.clear();
  const std::size_t stride = all.targets.size() / want;
  for (std::size_t i = stride / 2; i < all.targets.size(); i += stride)
    t.targets.push_back(all.targets[i]);
  return t;
}

std::unique_ptr<AimFixture> make_fixture(const AimCase& c) {
  auto f = std::make_unique<AimFixture>();
  const Scene in_place = c.make();
  if (in_place.prim_count() == 0) return nullptr;
  f->scene = translate_scene(in_place, c.offset);
  f->targets = thinned(mesh_aim_targets(f->scene), c.max_targets);
  const Bounds b = in_place.bounds();
  const double radius = 0.5 * glm::length(glm::dvec3(b.hi) - glm::dvec3(b.lo));
  const glm::dvec3 eye = glm::dvec3(default_camera_for(b).eye) + c.offset;
  const AimedRays sets[] = {aim_from_eye(f->targets, eye),
                            aim_from_around(f->targets, 2, 45.0, 3.0 * radius, 17),
                            aim_along_axes(f->targets, 3.0 * radius)};
  for (int k = 0; k < 3; ++k) {
    f->rays.insert(f->rays.end(), sets[k].rays.begin(), sets[k].rays.end());
    f->set.insert(f->set.end(), sets[k].rays.size(), k);
  }
  const ReferenceTracer ref(f->scene);
  f->exact.resize(f->rays.size());
  tbb::parallel_for(std::size_t{0}, f->rays.size(),
                    [&](std::size_t i) { f->exact[i] = ref.closest(f->rays[i]); });
  return f;
}

using Param = std::tuple<std::string, Layout, Traversal, std::size_t>;

std::string param_name(const testing::TestParamInfo<Param>& info) {
  return std::get<0>(info.param) + "_" + layout_name(std::get<1>(info.param)) + "_" +
         traversal_name(std::get<2>(info.param)) + "_" + aim_cases()[std::get<3>(info.param)].name;
}

class AimedRayConformance : public testing::TestWithParam<Param> {};

TEST_P(AimedRayConformance, ClosedMeshesHaveNoCracks) {
  const auto& [backend_name, layout, traversal, case_index] = GetParam();
  std::unique_ptr<Backend> backend;
  OCT_BACKEND_OR_SKIP(backend, backend_name)
  const AimCase& c = aim_cases()[case_index];
  const auto fx = make_fixture(c);
  if (!fx) GTEST_SKIP() << "case " << c.name << " needs a model from ../shared/models (absent)";
  ASSERT_GT(fx->targets.targets.size(), 0u);
  PipelineOptions o;
  o.layout = layout;
  o.traversal = traversal;
  o.octree.max_depth = c.max_depth;
  o.octree.max_prims_per_leaf = c.max_prims;
  const PreparedRun run = prepare_run(fx->scene, o);
  const auto ds = backend->upload(run.prepared);
  std::vector<OctHit> hits;
  backend->trace(*ds, fx->rays, hits);
  ASSERT_EQ(hits.size(), fx->rays.size());

  const ReferenceTracer ref(fx->scene);
  std::vector<HitJudgement> j(hits.size());
  tbb::parallel_for(std::size_t{0}, hits.size(), [&](std::size_t i) {
    j[i] = judge_hit_detail(ref, fx->rays[i], hits[i], fx->exact[i]);
  });
  struct Count {
    std::size_t rays = 0, misses = 0, cracks = 0, mismatches = 0, ties = 0;
  } count[3];
  for (std::size_t i = 0; i < hits.size(); ++i) {
    Count& k = count[fx->set[i]];
    ++k.rays;
    k.misses += hits[i].prim < 0;
    k.cracks += j[i].crack;
    k.mismatches += j[i].verdict == HitVerdict::Mismatch && !j[i].crack;
    k.ties += j[i].verdict == HitVerdict::Tie;
    if (j[i].verdict == HitVerdict::Mismatch && k.cracks + k.mismatches <= 3)
      ADD_FAILURE() << kSetNames[fx->set[i]] << " ray " << i << (j[i].crack ? " (crack)" : "")
                    << ": kernel prim " << hits[i].prim << " t " << hits[i].t << ", reference prim "
                    << fx->exact[i].prim << " t " << fx->exact[i].t;
  }
  for (int s = 0; s < 3; ++s) {
    const Count& k = count[s];
    std::printf(
        "aimed %s %s %s:%s %s: %zu rays, %zu misses, %zu cracks, %zu other mismatches, %zu "
        "ties\n",
        c.name.c_str(), backend->name().c_str(), layout_name(layout), traversal_name(traversal),
        kSetNames[s], k.rays, k.misses, k.cracks, k.mismatches, k.ties);
    RecordProperty(std::string(kSetNames[s]) + "_ties", static_cast<int>(k.ties));
    EXPECT_GT(k.rays, 0u) << kSetNames[s] << ": no ray passed the angle test";
    EXPECT_EQ(k.misses, 0u) << kSetNames[s];
    EXPECT_EQ(k.cracks, 0u) << kSetNames[s];
    EXPECT_EQ(k.mismatches, 0u) << kSetNames[s];
  }

  o.accuracy = AccuracyOptions{TriangleTest::MollerTrumbore};
  const PreparedRun mt_run = prepare_run(fx->scene, o);
  const auto mt_ds = backend->upload(mt_run.prepared);
  backend->trace(*mt_ds, fx->rays, hits);
  ASSERT_EQ(hits.size(), fx->rays.size());
  std::size_t mt_misses[3] = {0, 0, 0};
  for (std::size_t i = 0; i < hits.size(); ++i) mt_misses[fx->set[i]] += hits[i].prim < 0;
  for (int s = 0; s < 3; ++s) {
    std::printf("aimed %s %s %s:%s %s --triangle mt: %zu of %zu rays missed (%.3f%%)\n",
                c.name.c_str(), backend->name().c_str(), layout_name(layout),
                traversal_name(traversal), kSetNames[s], mt_misses[s], count[s].rays,
                100.0 * static_cast<double>(mt_misses[s]) / static_cast<double>(count[s].rays));
    RecordProperty(std::string(kSetNames[s]) + "_mt_misses",
                   std::to_string(mt_misses[s]) + " of " + std::to_string(count[s].rays));
  }
}

std::vector<Param> all_params() {
  std::vector<Param> v;
  for (const char* backend : {"tbb", "opencl", "cuda"})
    for (const auto& [layout, traversal] : layout_traversal_pairs())
      for (std::size_t i = 0; i < aim_cases().size(); ++i)
        v.emplace_back(backend, layout, traversal, i);
  return v;
}

INSTANTIATE_TEST_SUITE_P(AllBackends, AimedRayConformance, testing::ValuesIn(all_params()),
                         param_name);

}  // namespace
}  // namespace octrace
