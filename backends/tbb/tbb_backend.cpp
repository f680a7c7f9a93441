#include "tbb_backend.h"

#include <fmt/format.h>
#include <tbb/info.h>
#include <tbb/version.h>

#include <cstdlib>
#include <new>
#include <string_view>
#include <thread>

#include "common/test_fault.h"
#include "octrace/error.h"
#include "octrace/kernel_variants.h"
#include "octrace/timing.h"
#include "tbb_entry.h"

namespace octrace {

namespace {

using tbb_kernel::Variant;

std::size_t scene_bytes(const PreparedScene& s) {
  std::size_t bytes = 0;
#define OCT_X_BYTES(type, name) bytes += s.name.size() * sizeof(type);
  OCT_SCENE_BUFFERS(OCT_X_BYTES)
#undef OCT_X_BYTES
  return bytes;
}

// Whether trace and render walk the tree eight rays at a time (tbb_kernel::Packets): where it
// pays unless OCTRACE_TBB_PACKETS is "off" (ray by ray, as the OpenCL and CUDA backends trace:
// for measuring what packets gain) or "on" (every kernel copy, the baseline ones too: for the test
// that packets give the same bits). Read at each call.
int use_packets() {
  const char* v = std::getenv("OCTRACE_TBB_PACKETS");
  if (v == nullptr) return tbb_kernel::kPacketsAuto;
  if (std::string_view(v) == "off") return tbb_kernel::kPacketsOff;
  if (std::string_view(v) == "on") return tbb_kernel::kPacketsOn;
  return tbb_kernel::kPacketsAuto;
}

class TbbScene : public DeviceScene {
 public:
  explicit TbbScene(const PreparedScene& s) : data(s) { choose(); }
  // Takes the buffers and leaves the caller's info and layout_stats as they were.
  explicit TbbScene(PreparedScene&& s) {
#define OCT_X_TAKE(type, name) data.name = std::move(s.name);
    OCT_SCENE_BUFFERS(OCT_X_TAKE)
#undef OCT_X_TAKE
    data.info = s.info;
    data.layout_stats = s.layout_stats;
    choose();
  }
  void choose() {
    const std::size_t chosen = choose_kernel_variant(data.info);
    kernel = &tbb_kernel::variants()[chosen];
    info = data.info;
    variant = kernel_variants()[chosen].name;
  }
  PreparedScene data;  // the resident copy: host memory is this backend's device memory
  const Variant* kernel = nullptr;
  std::vector<OctLight> lights;

  OctKernelGlobals globals() const {
    OctKernelGlobals kg{};
#define OCT_X_BIND(type, name) kg.name = data.name.data();
    OCT_SCENE_BUFFERS(OCT_X_BIND)
#undef OCT_X_BIND
    kg.lights = lights.data();
    kg.info = info;
    return kg;
  }
};

class TbbBackend : public Backend {
 public:
  explicit TbbBackend(const BackendOptions& opts) : tile_w_(opts.block_x), tile_h_(opts.block_y) {
    if (tile_w_ == 0 || tile_h_ == 0 || tile_w_ * tile_h_ > 1u << 16)
      throw OptionError("--block",
                        fmt::format("{}x{} is not a usable tile size", tile_w_, tile_h_));
  }
  std::string name() const override { return "tbb"; }
  std::string device_description() const override {
    return fmt::format("TBB {} on {} threads, kernel for {}", TBB_VERSION_STRING,
                       tbb::info::default_concurrency(), tbb_kernel::isa_name());
  }
  std::uint32_t supported_layouts() const override { return kAllLayoutBits; }
  std::uint32_t supported_traversals() const override { return kAllTraversalBits; }
  bool reads_leaf_corners() const override { return true; }

  std::unique_ptr<DeviceScene> upload(const PreparedScene& scene) override {
    check_backend_supports(*this, scene.info);
    check_prepared_scene(scene, "tbb");
    // Host memory is this backend's device memory: running out of it while making the resident
    // copy is its "device out of memory", reported as such rather than as a bare std::bad_alloc.
    try {
      // The test hook tbb-alloc fails the copy as an exhausted heap would.
      if (test_fault(TestFault::TbbAlloc)) throw std::bad_alloc();
      return std::make_unique<TbbScene>(scene);
    } catch (const std::bad_alloc&) {
      throw out_of_memory(scene);
    }
  }

  // The same checks, and the caller's buffers become the resident scene: no copy.
  std::unique_ptr<DeviceScene> adopt(PreparedScene&& scene) override {
    check_backend_supports(*this, scene.info);
    check_prepared_scene(scene, "tbb");
    try {
      if (test_fault(TestFault::TbbAlloc)) throw std::bad_alloc();
      return std::make_unique<TbbScene>(std::move(scene));
    } catch (const std::bad_alloc&) {
      throw out_of_memory(scene);
    }
  }

  static ResourceError out_of_memory(const PreparedScene& scene) {
    const double bytes = static_cast<double>(scene_bytes(scene));
    return ResourceError(fmt::format(
        "tbb: out of host memory making the backend's resident copy of the scene ({:.1f} {})",
        bytes >= 1048576.0 ? bytes / 1048576.0 : bytes / 1024.0,
        bytes >= 1048576.0 ? "MiB" : "KiB"));
  }

  RenderTimings render(DeviceScene& ds, const FrameParams& frame,
                       std::vector<OctPixel>& pixels) override {
    auto& s = static_cast<TbbScene&>(ds);
    s.lights = frame.lights;
    pixels.resize(band_pixel_count(frame.frame, "tbb"));
    const OctKernelGlobals kg = s.globals();
    const auto t0 = SteadyClock::now();
    s.kernel->render(kg, frame.frame, pixels.data(), tile_w_, tile_h_, use_packets());
    RenderTimings t;
    t.kernel_ms = ms_since(t0);
    return t;
  }

  RenderTimings trace(DeviceScene& ds, const std::vector<OctRay>& rays,
                      std::vector<OctHit>& hits) override {
    auto& s = static_cast<TbbScene&>(ds);
    if (s.lights.empty()) s.lights.push_back(OctLight{});
    hits.resize(rays.size());
    const OctKernelGlobals kg = s.globals();
    const auto t0 = SteadyClock::now();
    s.kernel->trace(kg, rays.data(), static_cast<std::uint32_t>(rays.size()), hits.data(),
                    use_packets());
    RenderTimings t;
    t.kernel_ms = ms_since(t0);
    return t;
  }

  std::vector<std::uint32_t> probe_struct_layout() override {
    std::vector<std::uint32_t> out(256, 0);
    // Struct layout does not depend on the variant; any compiled one answers.
    tbb_kernel::variants().front().probe(out.data());
    return out;
  }

 private:
  unsigned tile_w_, tile_h_;
};

}  // namespace

std::unique_ptr<Backend> make_tbb_backend(const BackendOptions& opts) {
  return std::make_unique<TbbBackend>(opts);
}

BackendStatus tbb_backend_status(const BackendOptions&) {
  return {
      "tbb", true, true,
      fmt::format("TBB {} on {} threads", TBB_VERSION_STRING, tbb::info::default_concurrency())};
}

}  // namespace octrace
