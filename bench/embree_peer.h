// Intel Embree 3 as a peer of octrace for bench_peer: an octrace Scene's geometry in an Embree
// scene, and a frame of octrace's primary rays traced through it on all threads.
//
// Geometry: triangles as RTC_GEOMETRY_TYPE_TRIANGLE (geometry id 0), spheres as
// RTC_GEOMETRY_TYPE_SPHERE_POINT (true spheres; geometry id 1), so that octrace's primitive id
// (triangles first, then spheres: scene.h) is primID for geometry 0 and triangle count + primID
// for geometry 1. Scenes use RTC_SCENE_FLAG_NONE and RTC_BUILD_QUALITY_MEDIUM, Embree's defaults,
// or RTC_SCENE_FLAG_ROBUST on request.
#pragma once

#include <embree3/rtcore.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "octrace/kernel_types.h"
#include "octrace/scene.h"

namespace octrace::bench::embree {

struct DeviceDeleter {
  void operator()(RTCDeviceTy* d) const { rtcReleaseDevice(d); }
};
struct SceneDeleter {
  void operator()(RTCSceneTy* s) const { rtcReleaseScene(s); }
};
using Device = std::unique_ptr<RTCDeviceTy, DeviceDeleter>;
using SceneHandle = std::unique_ptr<RTCSceneTy, SceneDeleter>;

// rtcNewDevice with this configuration string ("" for Embree's defaults); throws Error on failure.
Device make_device(const std::string& config);
std::string version(RTCDevice device);  // "3.13.5"

// The scene's geometry, committed; *commit_ms is the time of rtcCommitScene alone (the BVH build).
// `robust`: RTC_SCENE_FLAG_ROBUST instead of RTC_SCENE_FLAG_NONE (Embree's robust traversal and
// intersection, which avoid the optimizations that cost accuracy: the closer peer of octrace's
// watertight test and widened slabs). Throws Error naming the step where Embree reports an error.
SceneHandle make_scene(RTCDevice device, const Scene& scene, bool robust, double* commit_ms);

// Closest hits of a frame in octrace's terms: primitive id (-1 for a miss) and t (INFINITY for a
// miss), one per ray.
struct Hits {
  std::vector<std::int32_t> prim;
  std::vector<float> t;
};

enum class Mode { Single, Packet8 };
const char* mode_name(Mode m);  // "rtcIntersect1", "rtcIntersect8"

// One frame: every ray of `rays` (width x height, row order, top row first) through the scene, a
// tbb::parallel_for with one 8x8 pixel tile per task: rtcIntersect1 per ray, or rtcIntersect8 per
// 8 consecutive pixels of a tile row (the valid mask covers a tile cut by the image's edge).
// `triangles` is the scene's triangle count, for the id mapping.
void trace_frame(RTCScene scene, Mode mode, const std::vector<OctRay>& rays, unsigned width,
                 unsigned height, std::size_t triangles, Hits& out);

// The pixels of a width x height image in the order trace_frame takes them: tile after tile (the
// tiles of 8x8 pixels in row order), each tile's rows top first. octrace's trace call gets the
// rays in this order too, so that both tracers walk the same rays in the same order.
std::vector<std::uint32_t> tile_order(unsigned width, unsigned height);

}  // namespace octrace::bench::embree
