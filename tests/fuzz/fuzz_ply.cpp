// libFuzzer harness: the PLY loader (ascii and both binary byte orders).
#include "fuzz_support.h"
#include "octrace/error.h"
#include "octrace/scenes.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = octrace::fuzz::write("in.ply", data, size);
  try {
    octrace::load_ply(path);
  } catch (const octrace::Error&) {
  }
  return 0;
}
