// libFuzzer harness: the JSON scene loader, through load_scene as the command line calls it. Mesh
// files it names are looked up beside it: tri.obj and tri.ply exist there.
#include "fuzz_support.h"
#include "octrace/error.h"
#include "octrace/scenes.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const bool meshes = [] {
    const std::string obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    const std::string ply =
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty "
        "float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 "
        "0\n0 1 0\n3 0 1 2\n";
    octrace::fuzz::write("tri.obj", reinterpret_cast<const std::uint8_t*>(obj.data()), obj.size());
    octrace::fuzz::write("tri.ply", reinterpret_cast<const std::uint8_t*>(ply.data()), ply.size());
    return true;
  }();
  (void)meshes;
  const std::string path = octrace::fuzz::write("in.json", data, size);
  try {
    octrace::load_scene(path);
  } catch (const octrace::Error&) {
  }
  return 0;
}
