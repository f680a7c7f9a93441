// The CUDA backend: glue between the Backend interface and the nvcc-compiled kernel variants.
//
// - upload(): one cudaMalloc + cudaMemcpy per OCT_SCENE_BUFFERS entry, once; the scene stays
//   resident until its DeviceScene is destroyed (the thesis's build once, upload once,
//   section 4.1).
// - render(): only the OctFrame (a kernel argument, by value) and the lights (copied into a buffer
//   kept with the scene) cross per frame; the kernel parameters are the OctKernelGlobals struct of
//   device pointers plus the scene info, by value.
// - Every CUDA call and launch is checked; failures are octrace::Error naming the call and the
//   CUDA error. Kernel times come from CUDA events around the launch.
// - Without a usable device (no driver, no GPU) nothing crashes: make_cuda_backend throws
//   BackendUnavailable and cuda_backend_status reports compiled but not usable.
#include "cuda_backend.h"

#include <fmt/format.h>

#include <algorithm>
#include <cstddef>
#include <limits>
#include <map>

#include "common/device_choice.h"
#include "cuda_api.h"
#include "launch.h"
#include "octrace/error.h"
#include "octrace/image_io.h"
#include "octrace/kernel_types.h"
#include "octrace/kernel_variants.h"
#include "octrace/timing.h"

#ifndef OCTRACE_CUDA_ARCHITECTURES_STRING
#define OCTRACE_CUDA_ARCHITECTURES_STRING "unknown"
#endif

namespace octrace {

namespace {

using cuda_detail::DeviceBuffer;
using cuda_detail::KernelAttributes;
using cuda_detail::KernelVariantFns;

constexpr unsigned kMaxThreadsPerBlock = 1024;  // every CUDA device since compute capability 2.0

using Clock = SteadyClock;

std::string no_device_message(const std::string& reason) {
  return "compiled, but no CUDA device: " + reason;
}

void validate_block(const BackendOptions& opts) {
  const unsigned long long threads =
      static_cast<unsigned long long>(opts.block_x) * static_cast<unsigned long long>(opts.block_y);
  if (opts.block_x == 0 || opts.block_y == 0 || threads > kMaxThreadsPerBlock)
    throw OptionError("--block",
                      fmt::format("{}x{} is not a CUDA block shape: block_x * block_y must "
                                  "be between 1 and {}",
                                  opts.block_x, opts.block_y, kMaxThreadsPerBlock));
}

// --device: empty for device 0, a decimal index, or a case-insensitive substring of the name.
int select_device(const std::string& spec, int count) {
  if (spec.empty()) return 0;
  std::vector<std::string> names;
  for (int i = 0; i < count; ++i) names.push_back(cuda_detail::device_props(i).name);
  return static_cast<int>(*choose_device(spec, names, "CUDA", "the device name"));
}

// The kernels exist for the architectures the build named; a device outside them (and too old
// for the embedded PTX) has no image, which is unusable rather than an error mid-render.
void check_kernel_image(const cuda_detail::DeviceProps& p) {
  std::size_t n = 0;
  const KernelVariantFns* v = cuda_detail::kernel_variant_fns(&n);
  KernelAttributes attrs;
  const int rc = n > 0 ? v[0].attributes(&attrs) : 0;
  if (rc != 0)
    throw BackendUnavailable(
        fmt::format("cuda: {} cannot run the kernels ({}); they were built for architectures {}: "
                    "reconfigure with "
                    "-DOCTRACE_CUDA_ARCHITECTURES={}{}",
                    cuda_detail::describe(p), cuda_detail::error_string(rc),
                    OCTRACE_CUDA_ARCHITECTURES_STRING, p.major, p.minor));
}

class CudaScene : public DeviceScene {
 public:
#define OCT_X_DEVICE_BUFFER(type, name) DeviceBuffer name;
  OCT_SCENE_BUFFERS(OCT_X_DEVICE_BUFFER)
#undef OCT_X_DEVICE_BUFFER
  DeviceBuffer lights;  // per frame, kept so frames do not allocate
  DeviceBuffer pixels;  // render output, kept between frames of the same size or smaller
  DeviceBuffer rays, hits;
  DeviceBuffer counts;    // render_display's four ray counters
  OctKernelGlobals kg{};  // device pointers of the buffers above, and the info
  const KernelVariantFns* kernel = nullptr;
  const void* owner = nullptr;
};

template <class T, class Alloc>
void upload_vector(DeviceBuffer& buf, const std::vector<T, Alloc>& v, const char* what) {
  const std::size_t bytes = v.size() * sizeof(T);
  buf.reserve(std::max<std::size_t>(bytes, sizeof(T)), what);
  buf.upload(v.data(), bytes, what);
}

class CudaBackend : public Backend {
 public:
  explicit CudaBackend(const BackendOptions& opts)
      : block_x_(opts.block_x), block_y_(opts.block_y) {
    validate_block(opts);
    const cuda_detail::DeviceCount dc = cuda_detail::device_count();
    if (dc.count == 0) throw BackendUnavailable("cuda: " + no_device_message(dc.reason));
    device_ = select_device(opts.device, dc.count);
    props_ = cuda_detail::device_props(device_);
    try {
      cuda_detail::set_device(device_);
    } catch (const Error& e) {
      throw BackendUnavailable(
          fmt::format("cuda: {} is not usable: {}", cuda_detail::describe(props_), e.what()));
    }
    check_kernel_image(props_);
    if (block_x_ > static_cast<unsigned>(props_.max_block_dim_x) ||
        block_y_ > static_cast<unsigned>(props_.max_block_dim_y))
      throw OptionError("--block", fmt::format("{}x{} exceeds the block dimensions of {} ({}x{})",
                                               block_x_, block_y_, props_.name,
                                               props_.max_block_dim_x, props_.max_block_dim_y));
    timer_ = std::make_unique<cuda_detail::EventTimer>();
  }

  std::string name() const override { return "cuda"; }
  std::string device_description() const override { return cuda_detail::describe(props_); }
  std::uint32_t supported_layouts() const override { return kAllLayoutBits; }
  std::uint32_t supported_traversals() const override { return kAllTraversalBits; }

  std::unique_ptr<DeviceScene> upload(const PreparedScene& scene) override {
    check_backend_supports(*this, scene.info);
    check_prepared_scene(scene, "cuda");
    const std::size_t chosen = choose_kernel_variant(scene.info);
    std::size_t n = 0;
    const KernelVariantFns* fns = cuda_detail::kernel_variant_fns(&n);
    if (chosen >= n)
      throw Error(fmt::format("cuda: the variant table has {} entries, the variant list more", n));
    const KernelVariantFns* v = &fns[chosen];
    check_block_fits(*v, kernel_variants()[chosen].name);
    cuda_detail::set_device(device_);

    auto s = std::make_unique<CudaScene>();
    // CUDA reads no leaf corners (prepared_scene.h, cornerless_buffer).
    s->info = cornerless_info(scene.info);
    s->kernel = v;
    s->variant = kernel_variants()[chosen].name;
    s->owner = this;
#define OCT_X_UPLOAD(type, name)                                       \
  upload_vector(s->name, cornerless_buffer(scene, scene.name), #name); \
  s->kg.name = static_cast<const type*>(s->name.get());
    OCT_SCENE_BUFFERS(OCT_X_UPLOAD)
#undef OCT_X_UPLOAD
    // A trace has no lights; keep one zeroed light bound so every pointer is valid.
    upload_vector(s->lights, std::vector<OctLight>(1, OctLight{}), "lights");
    s->kg.lights = static_cast<const OctLight*>(s->lights.get());
    s->kg.info = s->info;
    return s;
  }

  RenderTimings render(DeviceScene& ds, const FrameParams& frame,
                       std::vector<OctPixel>& pixels) override {
    CudaScene& s = own(ds, "render");
    const std::size_t n_pixels = band_pixel_count(frame.frame, "cuda");
    RenderTimings t = launch_render(s, frame, n_pixels);
    const auto t_down = Clock::now();
    pixels.resize(n_pixels);
    s.pixels.download(pixels.data(), n_pixels * sizeof(OctPixel), "pixels");
    t.transfer_ms += ms_since(t_down);
    return t;
  }

  bool renders_display_to_device() const override { return true; }

  // The interop path: the render kernel into the scene's pixel buffer, then the display kernel
  // from it into the caller's buffer; only the four ray counters come back.
  RenderTimings render_display(DeviceScene& ds, const FrameParams& frame, void* device_rgba,
                               std::size_t bytes, RayCounts& rays) override {
    CudaScene& s = own(ds, "render_display");
    const std::size_t n_pixels = band_pixel_count(frame.frame, "cuda");
    if (bytes < n_pixels * 4)
      throw Error(
          fmt::format("cuda: render_display: the display buffer has {} bytes, the {} "
                      "pixels need {}",
                      bytes, n_pixels, n_pixels * 4));
    cuda_detail::set_device(device_);
    const int owner = cuda_detail::pointer_device(device_rgba);
    if (owner != device_)
      throw Error(fmt::format(
          "cuda: render_display: the display buffer is not memory of CUDA "
          "device {} (it is {})",
          device_, owner < 0 ? "host or unknown memory" : fmt::format("on device {}", owner)));
    if (srgb_.capacity() == 0) {
      const auto& table = srgb8_thresholds();
      srgb_.reserve(sizeof(table), "sRGB thresholds");
      srgb_.upload(table.data(), sizeof(table), "sRGB thresholds");
    }
    s.counts.reserve(4 * sizeof(unsigned long long), "ray counters");
    RenderTimings t = launch_render(s, frame, n_pixels);
    const std::string what = fmt::format("display kernel ({} pixels)", n_pixels);
    timer_->start();
    cuda_detail::check(
        cuda_detail::display_launch(static_cast<const OctPixel*>(s.pixels.get()),
                                    static_cast<std::uint32_t>(n_pixels),
                                    static_cast<const float*>(srgb_.get()), device_rgba,
                                    static_cast<unsigned long long*>(s.counts.get())),
        what.c_str());
    timer_->stop();
    t.kernel_ms += timer_->elapsed_ms(what.c_str());
    const auto t_down = Clock::now();
    unsigned long long c[4] = {0, 0, 0, 0};
    s.counts.download(c, sizeof(c), "ray counters");
    t.transfer_ms += ms_since(t_down);
    rays = RayCounts{c[0], c[1], c[2], c[3]};
    return t;
  }

  RenderTimings trace(DeviceScene& ds, const std::vector<OctRay>& rays,
                      std::vector<OctHit>& hits) override {
    CudaScene& s = own(ds, "trace");
    RenderTimings t;
    hits.resize(rays.size());
    if (rays.empty()) return t;
    if (rays.size() > std::numeric_limits<std::uint32_t>::max())
      throw Error(fmt::format("cuda: trace: {} rays exceed the 32-bit ray index", rays.size()));
    cuda_detail::set_device(device_);
    const auto count = static_cast<std::uint32_t>(rays.size());

    const auto t_up = Clock::now();
    upload_vector(s.rays, rays, "rays");
    s.hits.reserve(rays.size() * sizeof(OctHit), "hits");
    t.transfer_ms = ms_since(t_up);

    // One-dimensional blocks with as many threads as a render block.
    const std::string what = fmt::format("trace kernel (variant {}, {} threads per block)",
                                         s.variant, block_x_ * block_y_);
    timer_->start();
    cuda_detail::check(s.kernel->trace(s.kg, static_cast<const OctRay*>(s.rays.get()), count,
                                       static_cast<OctHit*>(s.hits.get()),
                                       cuda_detail::LaunchShape{block_x_, block_y_}),
                       what.c_str());
    timer_->stop();
    t.kernel_ms = timer_->elapsed_ms(what.c_str());

    const auto t_down = Clock::now();
    s.hits.download(hits.data(), hits.size() * sizeof(OctHit), "hits");
    t.transfer_ms += ms_since(t_down);
    return t;
  }

  std::vector<std::uint32_t> probe_struct_layout() override {
    cuda_detail::set_device(device_);
    const std::uint32_t n = cuda_detail::probe_word_count();
    DeviceBuffer out;
    out.reserve(n * sizeof(std::uint32_t), "probe output");
    cuda_detail::check(cuda_detail::probe_launch(static_cast<std::uint32_t*>(out.get()), n),
                       "probe kernel launch");
    cuda_detail::synchronize("the probe kernel");
    std::vector<std::uint32_t> words(n, 0u);
    out.download(words.data(), n * sizeof(std::uint32_t), "probe output");
    return words;
  }

 private:
  // Uploads the frame's lights and runs the render kernel into s.pixels (n_pixels of them), timed.
  RenderTimings launch_render(CudaScene& s, const FrameParams& frame, std::size_t n_pixels) {
    const OctFrame& f = frame.frame;
    if (f.light_count > frame.lights.size())
      throw Error(fmt::format("cuda: render: the frame names {} lights but {} were given",
                              f.light_count, frame.lights.size()));
    cuda_detail::set_device(device_);
    RenderTimings t;

    const auto t_up = Clock::now();
    const std::size_t n_lights = std::max<std::size_t>(f.light_count, 1);
    s.lights.reserve(n_lights * sizeof(OctLight), "lights");
    s.lights.upload(frame.lights.data(), f.light_count * sizeof(OctLight), "lights");
    s.kg.lights = static_cast<const OctLight*>(s.lights.get());  // reserve may have moved it
    const OctKernelGlobals kg = s.kg;
    s.pixels.reserve(n_pixels * sizeof(OctPixel), "pixels");
    t.transfer_ms = ms_since(t_up);

    const std::string what =
        fmt::format("render kernel (variant {}, {}x{} blocks)", s.variant, block_x_, block_y_);
    timer_->start();
    cuda_detail::check(s.kernel->render(kg, f, static_cast<OctPixel*>(s.pixels.get()),
                                        cuda_detail::LaunchShape{block_x_, block_y_}),
                       what.c_str());
    timer_->stop();
    t.kernel_ms = timer_->elapsed_ms(what.c_str());
    return t;
  }

  CudaScene& own(DeviceScene& ds, const char* op) {
    auto* s = dynamic_cast<CudaScene*>(&ds);
    if (s == nullptr || s->owner != this)
      throw Error(fmt::format("cuda: {}: the scene was not uploaded by this CUDA backend", op));
    return *s;
  }

  // The render kernel's register and local-memory use caps its block size below 1024 on some
  // devices; refuse such a block up front rather than fail the launch.
  void check_block_fits(const KernelVariantFns& v, const char* name) {
    auto it = attributes_.find(&v);
    if (it == attributes_.end()) {
      cuda_detail::set_device(device_);
      KernelAttributes a;
      cuda_detail::check(v.attributes(&a), "cudaFuncGetAttributes");
      it = attributes_.emplace(&v, a).first;
    }
    const unsigned threads = block_x_ * block_y_;
    const int cap = std::min(it->second.max_threads_render, it->second.max_threads_trace);
    if (threads > static_cast<unsigned>(cap))
      throw OptionError("--block",
                        fmt::format("{}x{} = {} threads exceeds the {} threads per block the {} "
                                    "kernels allow on {}",
                                    block_x_, block_y_, threads, cap, name, props_.name));
  }

  unsigned block_x_, block_y_;
  int device_ = 0;
  cuda_detail::DeviceProps props_;
  std::unique_ptr<cuda_detail::EventTimer> timer_;
  DeviceBuffer srgb_;  // octrace::srgb8_thresholds() for the display kernel, on first use
  std::map<const KernelVariantFns*, KernelAttributes> attributes_;
};

}  // namespace

std::unique_ptr<Backend> make_cuda_backend(const BackendOptions& opts) {
  return std::make_unique<CudaBackend>(opts);
}

BackendStatus cuda_backend_status(const BackendOptions& opts) {
  BackendStatus st{"cuda", true, false, ""};
  const cuda_detail::DeviceCount dc = cuda_detail::device_count();
  if (dc.count == 0) {
    st.detail = no_device_message(dc.reason);
    return st;
  }
  try {
    const int dev = select_device(opts.device, dc.count);
    const cuda_detail::DeviceProps p = cuda_detail::device_props(dev);
    cuda_detail::set_device(dev);
    check_kernel_image(p);
    st.usable = true;
    st.detail = cuda_detail::describe(p);
  } catch (const Error& e) {
    st.detail = e.what();
  }
  return st;
}

std::vector<std::string> cuda_info_lines() {
  std::vector<std::string> lines;
  const cuda_detail::DeviceCount dc = cuda_detail::device_count();
  if (dc.count == 0) {
    lines.push_back(
        "CUDA: " + no_device_message(dc.reason) +
        fmt::format(" (kernels built for architectures {})", OCTRACE_CUDA_ARCHITECTURES_STRING));
    return lines;
  }
  try {
    for (int i = 0; i < dc.count; ++i) {
      const cuda_detail::DeviceProps p = cuda_detail::device_props(i);
      if (i == 0)
        lines.push_back(
            fmt::format("CUDA: driver {}.{}, runtime {}.{}, {} device{}, kernels built for "
                        "architectures {}",
                        p.driver_version / 1000, p.driver_version % 1000 / 10,
                        p.runtime_version / 1000, p.runtime_version % 1000 / 10, dc.count,
                        dc.count == 1 ? "" : "s", OCTRACE_CUDA_ARCHITECTURES_STRING));
      lines.push_back(fmt::format(
          "CUDA device {}: {}, {} SMs, {:.1f} GiB, compute capability {}.{}", i, p.name, p.sm_count,
          static_cast<double>(p.total_memory) / (1024.0 * 1024.0 * 1024.0), p.major, p.minor));
    }
  } catch (const Error& e) {
    lines.push_back(std::string("CUDA: ") + e.what());
  }
  return lines;
}

}  // namespace octrace
