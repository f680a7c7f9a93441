// Embree 3 as bench_peer's peer (embree_peer.h).
#include "embree_peer.h"

#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "octrace/error.h"

namespace octrace::bench::embree {

namespace {

constexpr unsigned kTriangleGeometry = 0, kSphereGeometry = 1;
constexpr unsigned kTile = 8;

const char* error_name(RTCError e) {
  switch (e) {
    case RTC_ERROR_NONE:
      return "no error";
    case RTC_ERROR_INVALID_ARGUMENT:
      return "invalid argument";
    case RTC_ERROR_INVALID_OPERATION:
      return "invalid operation";
    case RTC_ERROR_OUT_OF_MEMORY:
      return "out of memory";
    case RTC_ERROR_UNSUPPORTED_CPU:
      return "unsupported CPU";
    case RTC_ERROR_CANCELLED:
      return "cancelled";
    default:
      return "unknown error";
  }
}

void check(RTCDevice device, const char* what) {
  const RTCError e = rtcGetDeviceError(device);
  if (e != RTC_ERROR_NONE) throw Error(fmt::format("Embree: {}: {}", what, error_name(e)));
}

std::int32_t octrace_prim(unsigned geom, unsigned prim, std::size_t triangles) {
  if (geom == RTC_INVALID_GEOMETRY_ID) return -1;
  return static_cast<std::int32_t>(geom == kTriangleGeometry ? prim : triangles + prim);
}

}  // namespace

Device make_device(const std::string& config) {
  RTCDevice d = rtcNewDevice(config.empty() ? nullptr : config.c_str());
  if (!d) {
    check(nullptr, "rtcNewDevice");
    throw Error("Embree: rtcNewDevice failed");
  }
  return Device(d);
}

std::string version(RTCDevice device) {
  return fmt::format("{}.{}.{}", rtcGetDeviceProperty(device, RTC_DEVICE_PROPERTY_VERSION_MAJOR),
                     rtcGetDeviceProperty(device, RTC_DEVICE_PROPERTY_VERSION_MINOR),
                     rtcGetDeviceProperty(device, RTC_DEVICE_PROPERTY_VERSION_PATCH));
}

SceneHandle make_scene(RTCDevice device, const Scene& scene, bool robust, double* commit_ms) {
  SceneHandle es(rtcNewScene(device));
  check(device, "rtcNewScene");
  rtcSetSceneFlags(es.get(), robust ? RTC_SCENE_FLAG_ROBUST : RTC_SCENE_FLAG_NONE);
  check(device, "rtcSetSceneFlags");
  rtcSetSceneBuildQuality(es.get(), RTC_BUILD_QUALITY_MEDIUM);
  if (!scene.triangles.empty()) {
    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
        g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), scene.vertices.size()));
    auto* idx = static_cast<unsigned*>(
        rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned),
                                scene.triangles.size()));
    check(device, "triangle buffers");
    for (std::size_t i = 0; i < scene.vertices.size(); ++i)
      for (int c = 0; c < 3; ++c) v[3 * i + c] = scene.vertices[i][c];
    for (std::size_t i = 0; i < scene.triangles.size(); ++i)
      for (int c = 0; c < 3; ++c) idx[3 * i + c] = scene.triangles[i].v[c];
    rtcCommitGeometry(g);
    rtcAttachGeometryByID(es.get(), g, kTriangleGeometry);
    rtcReleaseGeometry(g);
    check(device, "triangle geometry");
  }
  if (!scene.spheres.empty()) {
    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_SPHERE_POINT);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
        g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4, 4 * sizeof(float), scene.spheres.size()));
    check(device, "sphere buffer");
    for (std::size_t i = 0; i < scene.spheres.size(); ++i) {
      const Sphere& s = scene.spheres[i];
      v[4 * i + 0] = s.centre.x;
      v[4 * i + 1] = s.centre.y;
      v[4 * i + 2] = s.centre.z;
      v[4 * i + 3] = s.radius;
    }
    rtcCommitGeometry(g);
    rtcAttachGeometryByID(es.get(), g, kSphereGeometry);
    rtcReleaseGeometry(g);
    check(device, "sphere geometry");
  }
  const auto t0 = std::chrono::steady_clock::now();
  rtcCommitScene(es.get());
  *commit_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  check(device, "rtcCommitScene");
  return es;
}

const char* mode_name(Mode m) { return m == Mode::Single ? "rtcIntersect1" : "rtcIntersect8"; }

void trace_frame(RTCScene scene, Mode mode, const std::vector<OctRay>& rays, unsigned width,
                 unsigned height, std::size_t triangles, Hits& out) {
  out.prim.resize(rays.size());
  out.t.resize(rays.size());
  const unsigned tiles_x = (width + kTile - 1) / kTile, tiles_y = (height + kTile - 1) / kTile;
  tbb::parallel_for(std::size_t{0}, std::size_t{tiles_x} * tiles_y, [&](std::size_t tile) {
    const unsigned x0 = static_cast<unsigned>(tile % tiles_x) * kTile;
    const unsigned y0 = static_cast<unsigned>(tile / tiles_x) * kTile;
    const unsigned x1 = std::min(width, x0 + kTile), y1 = std::min(height, y0 + kTile);
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    for (unsigned y = y0; y < y1; ++y) {
      const std::size_t row = static_cast<std::size_t>(y) * width;
      if (mode == Mode::Single) {
        for (unsigned x = x0; x < x1; ++x) {
          const OctRay& r = rays[row + x];
          RTCRayHit rh;
          rh.ray.org_x = r.org_tmin.x;
          rh.ray.org_y = r.org_tmin.y;
          rh.ray.org_z = r.org_tmin.z;
          rh.ray.tnear = r.org_tmin.w;
          rh.ray.dir_x = r.dir_tmax.x;
          rh.ray.dir_y = r.dir_tmax.y;
          rh.ray.dir_z = r.dir_tmax.z;
          rh.ray.time = 0.0f;
          rh.ray.tfar = r.dir_tmax.w;
          rh.ray.mask = 0xffffffffu;
          rh.ray.id = 0;
          rh.ray.flags = 0;
          rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
          rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
          rtcIntersect1(scene, &ctx, &rh);
          const bool hit = rh.hit.geomID != RTC_INVALID_GEOMETRY_ID;
          out.prim[row + x] = octrace_prim(rh.hit.geomID, rh.hit.primID, triangles);
          out.t[row + x] = hit ? rh.ray.tfar : INFINITY;
        }
      } else {
        RTCRayHit8 rh;  // RTC_ALIGN(32) members
        alignas(32) int valid[8];
        for (unsigned k = 0; k < 8; ++k) {
          const unsigned x = x0 + k;
          valid[k] = x < x1 ? -1 : 0;
          const OctRay& r = rays[row + (x < x1 ? x : x0)];
          rh.ray.org_x[k] = r.org_tmin.x;
          rh.ray.org_y[k] = r.org_tmin.y;
          rh.ray.org_z[k] = r.org_tmin.z;
          rh.ray.tnear[k] = r.org_tmin.w;
          rh.ray.dir_x[k] = r.dir_tmax.x;
          rh.ray.dir_y[k] = r.dir_tmax.y;
          rh.ray.dir_z[k] = r.dir_tmax.z;
          rh.ray.time[k] = 0.0f;
          rh.ray.tfar[k] = r.dir_tmax.w;
          rh.ray.mask[k] = 0xffffffffu;
          rh.ray.id[k] = k;
          rh.ray.flags[k] = 0;
          rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
          rh.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
        }
        rtcIntersect8(valid, scene, &ctx, &rh);
        for (unsigned k = 0; x0 + k < x1; ++k) {
          const bool hit = rh.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID;
          out.prim[row + x0 + k] = octrace_prim(rh.hit.geomID[k], rh.hit.primID[k], triangles);
          out.t[row + x0 + k] = hit ? rh.ray.tfar[k] : INFINITY;
        }
      }
    }
  });
}

std::vector<std::uint32_t> tile_order(unsigned width, unsigned height) {
  std::vector<std::uint32_t> order;
  order.reserve(std::size_t{width} * height);
  for (unsigned y0 = 0; y0 < height; y0 += kTile)
    for (unsigned x0 = 0; x0 < width; x0 += kTile)
      for (unsigned y = y0; y < std::min(height, y0 + kTile); ++y)
        for (unsigned x = x0; x < std::min(width, x0 + kTile); ++x) order.push_back(y * width + x);
  return order;
}

}  // namespace octrace::bench::embree
