// libFuzzer harness: the rays file reader of `octrace trace` (and the hits reader, same shape).
#include "fuzz_support.h"
#include "octrace/error.h"
#include "octrace/image_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = octrace::fuzz::write("in.rays", data, size);
  try {
    octrace::read_rays(path);
  } catch (const octrace::Error&) {
  }
  try {
    std::uint32_t w = 0, h = 0;
    octrace::read_hits(path, &w, &h);
  } catch (const octrace::Error&) {
  }
  return 0;
}
