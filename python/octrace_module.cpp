// The Python module `octrace` (pybind11, NumPy): octrace/octrace.h for scripts. Arrays cross as
// NumPy float32/int32 buffers; the GIL is released while a backend renders or traces; every
// octrace::Error becomes octrace.Error with the message the command line tool prints.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstring>
#include <string>

#include "octrace/octrace.h"

namespace py = pybind11;
namespace api = octrace::api;

namespace {

std::string shape_text(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

py::tuple trace(api::Renderer& r, const py::array& rays) {
  if (rays.ndim() != 2 || rays.shape(1) != 8)
    throw py::value_error(
        "rays: expected an (N, 8) array of origin, direction, tmin, tmax; got "
        "shape " +
        shape_text(rays));
  if (!rays.dtype().is(py::dtype::of<float>()))
    throw py::type_error("rays: expected dtype float32, got " +
                         py::str(rays.dtype()).cast<std::string>());
  // A C-contiguous float32 view (a copy only when the array is strided).
  const auto c = py::array_t<float, py::array::c_style>::ensure(rays);
  const std::size_t n = static_cast<std::size_t>(rays.shape(0));
  std::vector<api::Hit> hits(n);
  {
    py::gil_scoped_release unlocked;
    r.trace(c.data(), n, hits.data());
  }
  py::array_t<std::int32_t> prim(static_cast<py::ssize_t>(n));
  py::array_t<float> t(static_cast<py::ssize_t>(n));
  auto pm = prim.mutable_unchecked<1>();
  auto tm = t.mutable_unchecked<1>();
  for (std::size_t i = 0; i < n; ++i) {
    pm(static_cast<py::ssize_t>(i)) = hits[i].prim;
    tm(static_cast<py::ssize_t>(i)) = hits[i].t;
  }
  return py::make_tuple(prim, t);
}

using Vec3 = std::optional<std::array<float, 3>>;

py::array_t<float> render(api::Renderer& r, unsigned width, unsigned height, Vec3 eye, Vec3 target,
                          Vec3 up, std::optional<float> fov, unsigned max_bounces, unsigned spp,
                          const std::string& offset) {
  api::View v;
  v.width = width;
  v.height = height;
  v.eye = eye;
  v.target = target;
  v.up = up;
  v.fov = fov;
  v.max_bounces = max_bounces;
  v.spp = spp;
  v.offset = offset;
  api::Image img;
  {
    py::gil_scoped_release unlocked;
    img = r.render(v);
  }
  py::array_t<float> out(
      {static_cast<py::ssize_t>(height), static_cast<py::ssize_t>(width), py::ssize_t{3}});
  std::memcpy(out.mutable_data(), img.rgb.data(), img.rgb.size() * sizeof(float));
  return out;
}

}  // namespace

PYBIND11_MODULE(octrace, m) {
  m.doc() = "octrace: octree ray tracing on TBB, OpenCL and CUDA from one kernel source";
  static py::exception<octrace::Error> error(m, "Error", PyExc_RuntimeError);
  static py::exception<octrace::BackendUnavailable> unavailable(m, "BackendUnavailable",
                                                                error.ptr());
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const octrace::BackendUnavailable& e) {
      PyErr_SetString(unavailable.ptr(), e.what());
    } catch (const octrace::Error& e) {
      PyErr_SetString(error.ptr(), e.what());
    }
  });

  py::class_<api::Scene>(m, "Scene", "a loaded scene (octrace.load_scene)")
      .def_property_readonly("spec", &api::Scene::spec)
      .def_property_readonly("primitive_count", &api::Scene::primitive_count)
      .def_property_readonly("triangle_count", &api::Scene::triangle_count)
      .def_property_readonly("features", &api::Scene::features)
      .def("__repr__", [](const api::Scene& s) {
        return "<octrace.Scene " + s.spec() + ", " + std::to_string(s.primitive_count()) +
               " primitives>";
      });
  m.def("load_scene", &api::Scene::load, py::arg("spec"), py::arg("normals") = "file",
        "Loads a scene as the CLI's SCENE argument: a .json, .obj or .ply file or builtin:...",
        py::call_guard<py::gil_scoped_release>());

  py::class_<api::Renderer>(m, "Renderer", "a backend with the scene built and uploaded")
      .def(py::init(
               [](const api::Scene& scene, const std::string& backend, const std::string& layout,
                  const std::string& traversal, const std::string& device, int max_depth,
                  int max_prims_per_leaf, double max_layout_mb, const std::string& features,
                  const std::string& triangle, const std::string& sphere, const std::string& box) {
                 api::Settings s;
                 s.backend = backend;
                 s.layout = layout;
                 s.traversal = traversal;
                 s.device = device;
                 s.max_depth = max_depth;
                 s.max_prims_per_leaf = max_prims_per_leaf;
                 s.max_layout_mb = max_layout_mb;
                 s.features = features;
                 s.triangle = triangle;
                 s.sphere = sphere;
                 s.box = box;
                 py::gil_scoped_release unlocked;
                 return api::Renderer(scene, s);
               }),
           py::arg("scene"), py::kw_only(), py::arg("backend") = "tbb",
           py::arg("layout") = "sparse", py::arg("traversal") = "ordered", py::arg("device") = "",
           py::arg("max_depth") = 6, py::arg("max_prims_per_leaf") = 12,
           py::arg("max_layout_mb") = 2048.0, py::arg("features") = "auto",
           py::arg("triangle") = "watertight", py::arg("sphere") = "robust",
           py::arg("box") = "robust")
      .def("trace", &trace, py::arg("rays"),
           "Closest hits of an (N, 8) float32 array (origin, direction, tmin, tmax): (prim, t)")
      .def("render", &render, py::arg("width"), py::arg("height"), py::kw_only(),
           py::arg("eye") = py::none(), py::arg("target") = py::none(), py::arg("up") = py::none(),
           py::arg("fov") = py::none(), py::arg("max_bounces") = 5, py::arg("spp") = 1,
           py::arg("offset") = "error-bound", "Renders an (H, W, 3) float32 linear RGB image")
      .def_property_readonly("stats",
                             [](const api::Renderer& r) {
                               return py::module_::import("json").attr("loads")(r.stats_json());
                             })
      .def_property_readonly("backend", &api::Renderer::backend)
      .def_property_readonly("device", &api::Renderer::device)
      .def_property_readonly("layout", &api::Renderer::layout)
      .def_property_readonly("traversal", &api::Renderer::traversal);

  m.def("backends", [] {
    py::list out;
    for (const api::BackendInfo& b : api::backends())
      out.append(py::dict(py::arg("name") = b.name, py::arg("compiled") = b.compiled,
                          py::arg("usable") = b.usable, py::arg("detail") = b.detail));
    return out;
  });
  m.attr("__version__") = api::version();
}
