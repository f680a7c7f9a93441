// The OpenCL backend: the resident scene and the per-frame launches. Device choice is in
// opencl_devices.cpp, contexts and the program cache in opencl_program.cpp; all kernel code lives
// in core/kernel, backends/opencl/kernel/entry.cl only wraps it, and this file only moves bytes
// and launches.
#include "opencl_backend.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string_view>

#include "common/test_fault.h"
#include "octrace/error.h"
#include "octrace/kernel_types.h"
#include "octrace/kernel_variants.h"
#include "octrace/struct_layout.h"
#include "octrace/timing.h"
#include "opencl_devices.h"
#include "opencl_handles.h"
#include "opencl_launch.h"
#include "opencl_program.h"

namespace octrace {

using namespace opencl_detail;

namespace {

// Rays per work item of the packet kernels: OCT_PACKET_LANES (core/kernel/octree/traverse_packet.h;
// tests/test_backend_packets.cpp would see rays left untraced if the two disagreed).
constexpr std::size_t kPacketLanes = 8;

// Whether a call runs the packet kernels (entry.cl's oct_render_packets and oct_trace_packets,
// eight rays per work item) or one ray per work item: packets on a CPU device, where PoCL makes
// vector code of a packet's loops and none of a walk spread over work items; one ray elsewhere (a
// GPU spreads work items over its lanes itself). OCTRACE_OPENCL_PACKETS=off or =on overrides
// that, read at each call: for the test that both give the same bits and for measuring the gain.
bool use_packets(bool cpu_device) {
  const char* v = std::getenv("OCTRACE_OPENCL_PACKETS");
  if (v != nullptr && std::string_view(v) == "off") return false;
  if (v != nullptr && std::string_view(v) == "on") return true;
  return cpu_device;
}

std::uint64_t g_max_alloc_override = 0;

// A device buffer that keeps its allocation between calls and grows when a call needs more.
struct GrowBuffer {
  Mem mem;
  std::size_t bytes = 0;
};

class OpenclDeviceScene : public DeviceScene {
 public:
#define OCT_X_SCENE_MEM(type, name) Mem name;
  OCT_SCENE_BUFFERS(OCT_X_SCENE_MEM)
#undef OCT_X_SCENE_MEM
  GrowBuffer lights, pixels, rays, hits;
  Kernel render_kernel, trace_kernel;
  std::array<std::size_t, 2> render_local{1, 1};  // work-group shape of every render launch
  std::size_t trace_local = 1;                    // work-group size of every trace launch
  // The packet kernels and their work-group shapes, counted in work items (packets).
  Kernel render_packets, trace_packets;
  std::array<std::size_t, 2> render_packets_local{1, 1};
  std::size_t trace_packets_local = 1;
  const void* owner = nullptr;
};

class OpenclBackend final : public Backend {
 public:
  OpenclBackend(const DeviceEntry& entry, const BackendOptions& opts)
      : entry_(entry), opts_(opts), dc_(device_context(entry)) {
    std::string cver =
        device_string(entry.device, CL_DEVICE_OPENCL_C_VERSION, "CL_DEVICE_OPENCL_C_VERSION");
    if (opencl_c_version(cver) < 102) {
      throw BackendUnavailable(fmt::format(
          "OpenCL: {} supports only {}; octrace needs OpenCL C 1.2", entry.label(), cver));
    }
    cl_uint units = device_value<cl_uint>(entry.device, CL_DEVICE_MAX_COMPUTE_UNITS,
                                          "CL_DEVICE_MAX_COMPUTE_UNITS");
    description_ = fmt::format("{} ({}, {} compute units, {})", entry.label(),
                               type_name(entry.type), units, cver);
    cl_int status = CL_SUCCESS;
    queue_.reset(clCreateCommandQueue(dc_.context, entry.device, 0, &status));
    check(status, "clCreateCommandQueue");
    limits_ = device_limits(entry.device);
  }

  std::string name() const override { return "opencl"; }
  std::string device_description() const override { return description_; }
  std::uint32_t supported_layouts() const override { return kAllLayoutBits; }
  std::uint32_t supported_traversals() const override { return kAllTraversalBits; }
  // On a CPU device, where the packet kernels run by default (use_packets) and test a leaf that
  // few lanes reach eight triangles at a time from the corners; the one-ray kernels never read
  // them (OCT_HAVE_LEAF_BLOCKS is the host's only).
  bool reads_leaf_corners() const override { return limits_.cpu; }

  std::unique_ptr<DeviceScene> upload(const PreparedScene& scene) override {
    check_backend_supports(*this, scene.info);
    check_prepared_scene(scene, "opencl");
    auto ds = std::make_unique<OpenclDeviceScene>();
    // The leaf corners go to a CPU device, whose packet kernels read them; elsewhere one unused
    // entry and the info without them (prepared_scene.h, cornerless_buffer).
    const bool corners = reads_leaf_corners();
    ds->info = corners ? scene.info : cornerless_info(scene.info);
    ds->owner = this;
#define OCT_X_UPLOAD(type, bname) \
  ds->bname = create_input(#bname, corners ? scene.bname : cornerless_buffer(scene, scene.bname));
    OCT_SCENE_BUFFERS(OCT_X_UPLOAD)
#undef OCT_X_UPLOAD
    // Lights change per frame; until the first frame the kernels see one zeroed light.
    const std::vector<OctLight> no_light(1, OctLight{});
    ds->lights.mem = create_input("lights", no_light);
    ds->lights.bytes = sizeof(OctLight);

    cl_program program =
        cached_program(dc_, scene.info.layout, scene.info.traversal, scene.info.features);
    ds->variant = exact_variant_name(scene.info);
    const std::pair<Kernel*, const char*> kernels[] = {{&ds->render_kernel, "oct_render"},
                                                       {&ds->trace_kernel, "oct_trace"},
                                                       {&ds->render_packets, "oct_render_packets"},
                                                       {&ds->trace_packets, "oct_trace_packets"}};
    for (const auto& [kernel, kname] : kernels) {
      *kernel = create_kernel(program, kname);
      cl_kernel k = kernel->get();
#define OCT_X_BIND(type, bname) set_mem_arg(k, kArg_##bname, ds->bname, kname, #bname);
      OCT_SCENE_BUFFERS(OCT_X_BIND)
#undef OCT_X_BIND
      set_arg(k, kArgInfo, sizeof(OctSceneInfo), &ds->info, kname, "info");
    }
    ds->render_local =
        render_local_size(opts_.block_x, opts_.block_y,
                          kernel_limits(ds->render_kernel.get(), entry_.device), limits_);
    ds->trace_local =
        trace_local_size(kernel_limits(ds->trace_kernel.get(), entry_.device), limits_);
    // A packet work item covers kPacketLanes pixels of a row: the block's rows, and its width
    // in packets (at least one).
    ds->render_packets_local =
        render_local_size(std::max<std::size_t>(opts_.block_x / kPacketLanes, 1), opts_.block_y,
                          kernel_limits(ds->render_packets.get(), entry_.device), limits_);
    ds->trace_packets_local =
        trace_local_size(kernel_limits(ds->trace_packets.get(), entry_.device), limits_);
    return ds;
  }

  RenderTimings render(DeviceScene& scene, const FrameParams& params,
                       std::vector<OctPixel>& pixels) override {
    OpenclDeviceScene& s = own(scene);
    const OctFrame& f = params.frame;
    if (f.light_count > params.lights.size()) {
      throw Error(fmt::format("render: the frame names {} lights but {} were given", f.light_count,
                              params.lights.size()));
    }
    const std::size_t count = band_pixel_count(f, "opencl");
    pixels.resize(count);
    RenderTimings timings;

    auto t0 = SteadyClock::now();
    if (!params.lights.empty()) {
      ensure(s.lights, "lights", params.lights.size() * sizeof(OctLight), CL_MEM_READ_ONLY);
      write(s.lights, "lights", params.lights.data(), params.lights.size() * sizeof(OctLight));
    }
    // On a CPU device the kernel writes straight into the caller's vector (host_view); elsewhere
    // into a device buffer that is read back below.
    Mem out_view = host_view(CL_MEM_WRITE_ONLY, pixels.data(), count * sizeof(OctPixel));
    if (!out_view) ensure(s.pixels, "pixels", count * sizeof(OctPixel), CL_MEM_WRITE_ONLY);
    const Mem& out = out_view ? out_view : s.pixels.mem;
    timings.transfer_ms += ms_since(t0);

    const bool packets = use_packets(limits_.cpu);
    cl_kernel k = packets ? s.render_packets.get() : s.render_kernel.get();
    const char* kname = packets ? "oct_render_packets" : "oct_render";
    set_mem_arg(k, kArg_lights, s.lights.mem, kname, "lights");
    set_arg(k, kArgCall0, sizeof(OctFrame), &f, kname, "frame");
    set_mem_arg(k, kArgCall1, out, kname, "pixels");
    // The range is padded to whole work-groups; work-items outside the frame return at once.
    const std::size_t* local = packets ? s.render_packets_local.data() : s.render_local.data();
    const std::size_t columns =
        packets ? (f.width + kPacketLanes - 1) / kPacketLanes : std::size_t{f.width};
    const std::size_t global[2] = {round_up(columns, local[0]), round_up(f.row_count, local[1])};
    auto t1 = SteadyClock::now();
    check(clEnqueueNDRangeKernel(queue_.get(), k, 2, nullptr, global, local, 0, nullptr, nullptr),
          fmt::format("clEnqueueNDRangeKernel({}, {}x{} work-groups)", kname, local[0], local[1]));
    check(finish(), fmt::format("clFinish({})", kname));
    timings.kernel_ms = ms_since(t1);

    auto t2 = SteadyClock::now();
    if (out_view) {
      sync_host_view(out_view, "pixels", pixels.data(), count * sizeof(OctPixel));
    } else {
      check(clEnqueueReadBuffer(queue_.get(), s.pixels.mem.get(), CL_TRUE, 0,
                                count * sizeof(OctPixel), pixels.data(), 0, nullptr, nullptr),
            "clEnqueueReadBuffer(pixels)");
    }
    timings.transfer_ms += ms_since(t2);
    return timings;
  }

  RenderTimings trace(DeviceScene& scene, const std::vector<OctRay>& rays,
                      std::vector<OctHit>& hits) override {
    OpenclDeviceScene& s = own(scene);
    hits.resize(rays.size());
    RenderTimings timings;
    if (rays.empty()) return timings;
    if (rays.size() > std::numeric_limits<cl_uint>::max()) {
      throw Error(fmt::format("opencl: trace: {} rays exceed the 32-bit ray count", rays.size()));
    }
    auto t0 = SteadyClock::now();
    // As in render: on a CPU device the kernel reads the caller's rays and writes its hits in
    // place.
    Mem in_view = host_view(CL_MEM_READ_ONLY, rays.data(), rays.size() * sizeof(OctRay));
    Mem out_view =
        in_view ? host_view(CL_MEM_WRITE_ONLY, hits.data(), hits.size() * sizeof(OctHit)) : Mem();
    if (!in_view || !out_view) {
      in_view.reset();
      out_view.reset();
      ensure(s.rays, "rays", rays.size() * sizeof(OctRay), CL_MEM_READ_ONLY);
      write(s.rays, "rays", rays.data(), rays.size() * sizeof(OctRay));
      ensure(s.hits, "hits", hits.size() * sizeof(OctHit), CL_MEM_WRITE_ONLY);
    }
    const Mem& in = in_view ? in_view : s.rays.mem;
    const Mem& out = out_view ? out_view : s.hits.mem;
    timings.transfer_ms += ms_since(t0);

    const bool packets = use_packets(limits_.cpu);
    cl_kernel k = packets ? s.trace_packets.get() : s.trace_kernel.get();
    const char* kname = packets ? "oct_trace_packets" : "oct_trace";
    set_mem_arg(k, kArg_lights, s.lights.mem, kname, "lights");
    set_mem_arg(k, kArgCall0, in, kname, "rays");
    set_mem_arg(k, kArgCall1, out, kname, "hits");
    const cl_uint count = static_cast<cl_uint>(rays.size());
    set_arg(k, kArgCall2, sizeof(cl_uint), &count, kname, "count");
    // The range is padded to whole work-groups; work-items past the last ray return at once.
    const std::size_t local = packets ? s.trace_packets_local : s.trace_local;
    const std::size_t items =
        packets ? (rays.size() + kPacketLanes - 1) / kPacketLanes : rays.size();
    const std::size_t global = round_up(items, local);
    auto t1 = SteadyClock::now();
    check(clEnqueueNDRangeKernel(queue_.get(), k, 1, nullptr, &global, &local, 0, nullptr, nullptr),
          fmt::format("clEnqueueNDRangeKernel({}, work-groups of {})", kname, local));
    check(finish(), fmt::format("clFinish({})", kname));
    timings.kernel_ms = ms_since(t1);

    auto t2 = SteadyClock::now();
    if (out_view) {
      sync_host_view(out_view, "hits", hits.data(), hits.size() * sizeof(OctHit));
    } else {
      check(clEnqueueReadBuffer(queue_.get(), s.hits.mem.get(), CL_TRUE, 0,
                                hits.size() * sizeof(OctHit), hits.data(), 0, nullptr, nullptr),
            "clEnqueueReadBuffer(hits)");
    }
    timings.transfer_ms += ms_since(t2);
    return timings;
  }

  std::vector<std::uint32_t> probe_struct_layout() override {
    // The unspecialised program: struct layout does not depend on the variant, and probing it
    // also proves that the generic variant builds.
    cl_program program = cached_program(dc_, kGeneric, kGeneric, kGeneric);
    Kernel k = create_kernel(program, "oct_probe");
    const std::size_t n = probe_count();
    std::vector<std::uint32_t> out(n, 0u);
    Mem buf = create_buffer("probe", CL_MEM_WRITE_ONLY, n * sizeof(std::uint32_t), nullptr);
    set_mem_arg(k.get(), 0, buf, "oct_probe", "out");
    const std::size_t one = 1;
    check(
        clEnqueueNDRangeKernel(queue_.get(), k.get(), 1, nullptr, &one, &one, 0, nullptr, nullptr),
        "clEnqueueNDRangeKernel(oct_probe)");
    check(clEnqueueReadBuffer(queue_.get(), buf.get(), CL_TRUE, 0, n * sizeof(std::uint32_t),
                              out.data(), 0, nullptr, nullptr),
          "clEnqueueReadBuffer(probe)");
    return out;
  }

  // The probe writes one word per struct size and field offset, as many as the host's table.
  static std::size_t probe_count() { return host_struct_layout().size(); }

 private:
  OpenclDeviceScene& own(DeviceScene& scene) const {
    auto* s = dynamic_cast<OpenclDeviceScene*>(&scene);
    if (!s || s->owner != this) {
      throw Error("opencl: the scene was not uploaded by this OpenCL backend");
    }
    return *s;
  }

  std::uint64_t max_alloc() const {
    return g_max_alloc_override ? std::min<std::uint64_t>(g_max_alloc_override, dc_.max_alloc)
                                : dc_.max_alloc;
  }

  Mem create_buffer(const char* what, cl_mem_flags flags, std::size_t bytes, const void* host) {
    if (bytes > max_alloc()) {
      throw Error(fmt::format(
          "opencl: buffer {} needs {} bytes ({:.1f} MiB), more than the {} "
          "bytes ({:.1f} MiB) {} allows in one allocation "
          "(CL_DEVICE_MAX_MEM_ALLOC_SIZE)",
          what, bytes, bytes / 1048576.0, max_alloc(), max_alloc() / 1048576.0, entry_.label()));
    }
    cl_int status = CL_SUCCESS;
    // The test hook opencl-alloc answers as a device without the memory would, without the call.
    Mem m(test_fault(TestFault::OpenclAlloc)
              ? (status = CL_MEM_OBJECT_ALLOCATION_FAILURE, nullptr)
              : clCreateBuffer(dc_.context, flags, bytes, const_cast<void*>(host), &status));
    check(status, fmt::format("clCreateBuffer({})", what));
    return m;
  }

  template <class T, class Alloc>
  Mem create_input(const char* what, const std::vector<T, Alloc>& v) {
    return create_buffer(what, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, v.size() * sizeof(T),
                         v.data());
  }

  // A buffer over the caller's own memory (CL_MEM_USE_HOST_PTR), for a CPU device only: PoCL
  // then runs the kernel on that memory, which saves a copy of every ray, hit or pixel record per
  // call (16 MiB of pixels at 512x512). An empty handle (the caller copies instead) on other
  // devices, for an empty range, or when the driver refuses the pointer.
  Mem host_view(cl_mem_flags flags, const void* host, std::size_t bytes) {
    if (!limits_.cpu || bytes == 0 || host == nullptr || bytes > max_alloc()) return Mem();
    if (test_fault(TestFault::OpenclAlloc)) return Mem();
    cl_int status = CL_SUCCESS;
    Mem m(clCreateBuffer(dc_.context, flags | CL_MEM_USE_HOST_PTR, bytes, const_cast<void*>(host),
                         &status));
    if (status != CL_SUCCESS) return Mem();
    return m;
  }

  // Makes what the kernel wrote through a host_view visible in the caller's memory: a blocking
  // map, which OpenCL requires before the host reads a CL_MEM_USE_HOST_PTR buffer and which
  // returns a pointer into that memory (copied if the driver kept a device copy after all).
  void sync_host_view(const Mem& view, const char* what, void* host, std::size_t bytes) {
    cl_int status = CL_SUCCESS;
    void* p = clEnqueueMapBuffer(queue_.get(), view.get(), CL_TRUE, CL_MAP_READ, 0, bytes, 0,
                                 nullptr, nullptr, &status);
    check(status, fmt::format("clEnqueueMapBuffer({})", what));
    if (p != host) std::memcpy(host, p, bytes);
    check(clEnqueueUnmapMemObject(queue_.get(), view.get(), p, 0, nullptr, nullptr),
          fmt::format("clEnqueueUnmapMemObject({})", what));
    check(finish(), fmt::format("clFinish(unmap {})", what));
  }

  void ensure(GrowBuffer& b, const char* what, std::size_t bytes, cl_mem_flags flags) {
    if (b.mem && b.bytes >= bytes) return;
    b.mem.reset();
    b.bytes = 0;
    b.mem = create_buffer(what, flags, bytes, nullptr);
    b.bytes = bytes;
  }

  // Waits for the queue. A device lost or reset while a kernel runs reports it here; the test hook
  // opencl-lost returns what such a device returns after the kernel has really run.
  cl_int finish() {
    const cl_int status = clFinish(queue_.get());
    return test_fault(TestFault::OpenclLost) ? CL_OUT_OF_RESOURCES : status;
  }

  void write(GrowBuffer& b, const char* what, const void* data, std::size_t bytes) {
    check(clEnqueueWriteBuffer(queue_.get(), b.mem.get(), CL_TRUE, 0, bytes, data, 0, nullptr,
                               nullptr),
          fmt::format("clEnqueueWriteBuffer({})", what));
  }

  DeviceEntry entry_;
  BackendOptions opts_;
  DeviceContext& dc_;
  Queue queue_;
  std::string description_;
  DeviceLimits limits_;
};

}  // namespace

std::unique_ptr<Backend> make_opencl_backend(const BackendOptions& opts) {
  DeviceEntry e = select_device(opts);
  return std::make_unique<OpenclBackend>(e, opts);
}

BackendStatus opencl_backend_status(const BackendOptions& opts) {
  BackendStatus st;
  st.name = "opencl";
  st.compiled = true;
  try {
    auto b = make_opencl_backend(opts);
    st.usable = true;
    st.detail = b->device_description();
  } catch (const std::exception& e) {
    st.usable = false;
    st.detail = e.what();
  }
  return st;
}

namespace {

// What the generic program's kernels need and allow on one device, and the work-groups the
// backend launches them with (at the default --block): the numbers that decide whether a launch
// fits, which issue 7 showed matter on a CPU device.
std::vector<std::string> kernel_info_lines(const DeviceEntry& e) {
  std::vector<std::string> lines;
  try {
    DeviceContext& dc = device_context(e);
    cl_program program = cached_program(dc, kGeneric, kGeneric, kGeneric);
    const DeviceLimits device = device_limits(e.device);
    const BackendOptions defaults;
    lines.push_back(fmt::format("  device {} kernels of the generic program:", e.index));
    for (const char* name : {"oct_render", "oct_trace"}) {
      Kernel k = create_kernel(program, name);
      const KernelLimits kl = kernel_limits(k.get(), e.device);
      std::string launch;
      if (std::string(name) == "oct_render") {
        const auto l = render_local_size(defaults.block_x, defaults.block_y, kl, device);
        launch = fmt::format("{}x{}", l[0], l[1]);
      } else {
        launch = fmt::format("{}", trace_local_size(kl, device));
      }
      lines.push_back(
          fmt::format("    {}: {} bytes of private memory per work-item, work-groups "
                      "of up to {} (preferred multiple {}), launched in groups of {}",
                      name, kl.private_bytes, kl.work_group_size, kl.preferred_multiple, launch));
    }
  } catch (const std::exception& ex) {
    lines.push_back(fmt::format("  device {} kernels: {}", e.index, ex.what()));
  }
  return lines;
}

}  // namespace

std::vector<std::string> opencl_info_lines() {
  std::vector<std::string> lines;
  try {
    lines = device_info_lines();
    for (const DeviceEntry& e : enumerate_devices()) {
      for (std::string& l : kernel_info_lines(e)) lines.push_back(std::move(l));
    }
  } catch (const std::exception& e) {
    lines.push_back(e.what());
  }
  return lines;
}

namespace opencl_internal {

std::vector<float> run_float_kernel(const BackendOptions& opts, const std::string& source,
                                    const std::string& kernel, const std::vector<float>& in,
                                    std::size_t out_count) {
  DeviceContext& dc = device_context(select_device(opts));
  Program program =
      compile(dc, source, build_options(dc, kGeneric, kGeneric, kGeneric), "a test source");
  Kernel k = create_kernel(program.get(), kernel.c_str());
  cl_int status = CL_SUCCESS;
  std::vector<float> input = in.empty() ? std::vector<float>(1, 0.0f) : in;
  Mem in_buf(clCreateBuffer(dc.context, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                            input.size() * sizeof(float), input.data(), &status));
  check(status, "clCreateBuffer(in)");
  Mem out_buf(clCreateBuffer(dc.context, CL_MEM_WRITE_ONLY,
                             std::max<std::size_t>(out_count, 1) * sizeof(float), nullptr,
                             &status));
  check(status, "clCreateBuffer(out)");
  set_mem_arg(k.get(), 0, in_buf, kernel.c_str(), "in");
  set_mem_arg(k.get(), 1, out_buf, kernel.c_str(), "out");
  Queue queue(clCreateCommandQueue(dc.context, dc.device, 0, &status));
  check(status, "clCreateCommandQueue");
  const std::size_t one = 1;
  check(clEnqueueNDRangeKernel(queue.get(), k.get(), 1, nullptr, &one, &one, 0, nullptr, nullptr),
        "clEnqueueNDRangeKernel(" + kernel + ")");
  std::vector<float> out(out_count);
  if (out_count > 0) {
    check(clEnqueueReadBuffer(queue.get(), out_buf.get(), CL_TRUE, 0, out_count * sizeof(float),
                              out.data(), 0, nullptr, nullptr),
          "clEnqueueReadBuffer(out)");
  }
  check(clFinish(queue.get()), "clFinish");
  return out;
}

void set_max_alloc_override(std::uint64_t bytes) { g_max_alloc_override = bytes; }

}  // namespace opencl_internal
}  // namespace octrace
