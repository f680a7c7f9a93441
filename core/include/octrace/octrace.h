// The high-level library API of octrace: load a scene, pick a backend, layout, traversal and
// settings by the command line's names, render frames and trace rays, read the run's statistics.
// It hides the kernel dialect (no kernel structs, glm or backend headers); with octrace/error.h it
// is all an installed consumer includes (docs/library.md). The `octrace` tool is built on it.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "octrace/error.h"

/// The octrace library. Every failure is an octrace::Error (octrace/error.h) whose what() is the
/// message the `octrace` tool prints for the same mistake: OptionError names the command-line
/// option of the setting ("--layout: ..."), InputError the file and line, BackendUnavailable the
/// reason a backend cannot run.
namespace octrace::api {

/// \cond INTERNAL
namespace detail {
struct SceneData;
struct RendererData;
}  // namespace detail
/// \endcond

/// A loaded scene: immutable, cheap to copy (copies share the data), usable by many Renderers.
class Scene {
 public:
  /// Loads `spec` as the CLI's SCENE argument does: a .json, .obj or .ply file, or builtin:default,
  /// builtin:points:N[:seed], builtin:sphere[:subdiv], builtin:boxes, builtin:room. `normals` is
  /// the CLI's --normals: file, computed or flat.
  static Scene load(const std::string& spec, const std::string& normals = "file");

  const std::string& spec() const;      ///< the spec it was loaded from
  std::size_t primitive_count() const;  ///< triangles plus spheres
  std::size_t triangle_count() const;   ///< triangles (primitive ids 0 .. triangle_count-1)
  std::vector<std::string> input_files() const;  ///< every file the scene read
  /// The effects the scene calls for, by name (triangles, spheres, shadows, ...).
  std::vector<std::string> features() const;

  /// \cond INTERNAL
  const detail::SceneData& data() const {
    return *d_;
  }  // for the library's own use
     /// \endcond

 private:
  explicit Scene(std::shared_ptr<const detail::SceneData> d) : d_(std::move(d)) {}
  std::shared_ptr<const detail::SceneData> d_;
};

/// Where and how a Renderer runs; each field is the CLI option of the same name, with its default.
struct Settings {
  std::string backend = "tbb";          ///< --backend: tbb | opencl | cuda | auto
  std::string device;                   ///< --device: OpenCL/CUDA device index or name substring
  unsigned block_x = 8;                 ///< --block x: CUDA block / TBB tile width
  unsigned block_y = 8;                 ///< --block y: CUDA block / TBB tile height
  std::string layout = "sparse";        ///< --layout: exhaustive | linear | hash | sparse
  std::string traversal = "ordered";    ///< --traversal: bfs | ordered
  int max_depth = 6;                    ///< --max-depth: octree depth limit (root 0)
  int max_prims_per_leaf = 12;          ///< --max-prims-per-leaf (the thesis's mesh value)
  double max_layout_mb = 2048.0;        ///< --max-layout-mb: refuse larger layouts
  std::string features = "auto";        ///< --features: auto | all | triangles,spheres,shadows,...
  std::string triangle = "watertight";  ///< --triangle: watertight | mt
  std::string sphere = "robust";        ///< --sphere: robust | quadratic
  std::string box = "robust";           ///< --box: robust | plain
};

/// A point light: position and RGB intensity, as in a JSON scene's "lights".
struct Light {
  std::array<float, 3> position{0.0f, 0.0f, 0.0f};  ///< x, y, z
  std::array<float, 3> color{1.0f, 1.0f, 1.0f};     ///< linear RGB intensity
};

/// The camera and the per-frame knobs of a render; unset camera fields keep the scene's camera.
struct View {
  unsigned width = 512;                        ///< --width
  unsigned height = 512;                       ///< --height
  std::optional<std::array<float, 3>> eye;     ///< --eye
  std::optional<std::array<float, 3>> target;  ///< --target
  std::optional<std::array<float, 3>> up;      ///< --up
  std::optional<float> fov;                    ///< --fov: vertical, degrees
  unsigned max_bounces = 5;                    ///< --max-bounces (docs/shading.md)
  unsigned spp = 1;                            ///< --spp: samples per pixel
  std::string offset = "error-bound";          ///< --offset: error-bound | epsilon[:E] | none
  std::optional<std::vector<Light>> lights;    ///< replaces the scene's point lights when set
  /// A band of rows: render only image rows first_row .. first_row + row_count - 1 of the
  /// width x height image (0 rows: to the last row). Its pixels are exactly those rows of the
  /// whole frame, so bands rendered anywhere (other threads, processes, machines) tile the image.
  unsigned first_row = 0;
  unsigned row_count = 0;  ///< rows of the band; 0 with first_row 0 is the whole image
};

/// A ray as 8 floats, in the order of the rays file and of the Python (N, 8) array.
struct Ray {
  float origin[3];     ///< x, y, z
  float direction[3];  ///< need not be unit; t is in its units
  float tmin;          ///< the closest t accepted
  float tmax;          ///< the farthest t accepted; may be +inf
};

/// A closest hit: prim is -1 for a miss (t is then +inf).
struct Hit {
  std::int32_t prim = -1;           ///< primitive id (triangles first, then spheres); -1 for a miss
  float t = 0.0f;                   ///< distance along the ray in units of its direction's length
  std::uint32_t nodes_visited = 0;  ///< octree nodes the traversal read
  std::uint32_t flags = 0;          ///< bit 0: the bfs queue overflowed
};

/// A rendered frame: linear RGB (row order, top row first, 3 floats a pixel) and the closest
/// primary hit of each pixel.
struct Image {
  unsigned width = 0;      ///< pixels per row
  unsigned height = 0;     ///< rows (of the band, when the view asked for one)
  unsigned first_row = 0;  ///< the image row of the first row here (View::first_row)
  std::vector<float> rgb;  ///< width * height * 3 linear RGB values
  std::vector<Hit> hits;   ///< width * height primary hits
};

/// One backend with a resident scene: the octree is built and uploaded once, in the constructor,
/// and each render or trace sends only the camera or the rays. Calls from several threads are
/// safe and run one at a time.
class Renderer {
 public:
  /// Creates the backend, builds the octree and uploads it; the Error of the first bad setting,
  /// in the CLI's order (settings, backend, device, build).
  Renderer(const Scene& scene, const Settings& settings = {});
  ~Renderer();
  Renderer(Renderer&&) noexcept;             ///< moves the resident scene
  Renderer& operator=(Renderer&&) noexcept;  ///< moves the resident scene

  std::string backend() const;    ///< the backend's name (auto resolved)
  std::string device() const;     ///< its device, in one line
  std::string layout() const;     ///< the layout's name
  std::string traversal() const;  ///< the traversal's name

  /// Renders `frames` timed frames (after one untimed warm-up when warm_up is set) and returns the
  /// last; `after_frame(i)` runs after timed frame i. Updates stats_json().
  Image render(const View& view, int frames = 1, bool warm_up = false,
               const std::function<void(int)>& after_frame = {});
  /// The closest hit of each ray. NaN or infinite values (but tmax = +inf) are refused before any
  /// ray is traced. The pointer form takes n rays of 8 floats and writes n hits.
  std::vector<Hit> trace(const std::vector<Ray>& rays);
  /// trace() on n rays of 8 floats each, in Ray's order, writing n hits.
  void trace(const float* rays8, std::size_t n, Hit* hits);

  /// The statistics of the last render, exactly as `octrace render --stats-json` writes them
  /// (indented JSON text); after construction only the build fields are filled.
  std::string stats_json() const;
  std::uint64_t queue_overflows() const;  ///< of the last render: rays whose bfs queue overflowed

  /// \cond INTERNAL
  detail::RendererData& data() {
    return *d_;
  }  // for the library's own use
     /// \endcond

 private:
  std::unique_ptr<detail::RendererData> d_;
};

/// Checks a view against a scene without rendering (the errors render would throw for it).
void check_view(const Scene& scene, const View& view);

/// The view with every camera field and the lights filled in: the scene's camera (or the default
/// framing render uses) with the view's overrides, and the scene's lights unless the view gives
/// its own; rendering it renders the same frame as `view`.
View resolved_view(const Scene& scene, const View& view);

/// The backends this build knows, in the order `auto` prefers them, and whether each can run here.
struct BackendInfo {
  std::string name;       ///< tbb, opencl or cuda
  bool compiled = false;  ///< built into this library
  bool usable = false;    ///< a device to run on was found
  std::string detail;     ///< device description when usable, the reason when not
};
/// Every backend this build knows, with `device` chosen as Settings::device chooses.
std::vector<BackendInfo> backends(const std::string& device = {});

/// The library's version, "major.minor.patch".
std::string version();

}  // namespace octrace::api
