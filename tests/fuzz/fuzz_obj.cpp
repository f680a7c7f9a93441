// libFuzzer harness: the OBJ loader with its MTL. The input is the OBJ text, then optionally a
// line "#MTL" followed by the text of m.mtl, which the OBJ may name with `mtllib m.mtl`.
#include <cstring>

#include "fuzz_support.h"
#include "octrace/error.h"
#include "octrace/scenes.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::size_t split = text.find("\n#MTL\n");
  const std::string obj = text.substr(0, split);
  const std::string mtl = split == std::string::npos ? std::string() : text.substr(split + 6);
  octrace::fuzz::write("m.mtl", reinterpret_cast<const std::uint8_t*>(mtl.data()), mtl.size());
  const std::string path =
      octrace::fuzz::write("in.obj", reinterpret_cast<const std::uint8_t*>(obj.data()), obj.size());
  try {
    octrace::load_obj(path);
  } catch (const octrace::Error&) {
  }
  return 0;
}
