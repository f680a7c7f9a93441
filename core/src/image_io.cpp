#include "octrace/image_io.h"

#include <fmt/format.h>
#include <png.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "octrace/error.h"
#include "octrace/file_io.h"
#include "octrace/kernel_compat_host.h"

namespace octrace {

namespace display {
// clang-format off
#include "kernel/display/srgb8.h"
// clang-format on
}  // namespace display

void write_file_atomic(const std::string& path, const std::string& bytes) {
  // A temporary in the same folder, renamed over the target, so a reader never sees half a file
  // and a failed run leaves no output behind.
  // Renaming over a device, pipe or folder would replace it (as root, /dev/null itself), so an
  // existing target must be a regular file.
  std::error_code st_ec;
  const std::filesystem::file_status st = std::filesystem::status(path, st_ec);
  if (!st_ec && std::filesystem::exists(st) && !std::filesystem::is_regular_file(st))
    throw Error(
        fmt::format("{}: not a regular file (a folder, device or pipe); outputs are "
                    "written as a new file renamed into place, which would replace it",
                    path));
  const std::string tmp = fmt::format("{}.{}.tmp", path, static_cast<long>(::getpid()));
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) throw Error(fmt::format("{}: cannot create file: {}", path, std::strerror(errno)));
    f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    f.flush();
    if (!f) {
      std::remove(tmp.c_str());
      throw Error(fmt::format("{}: write failed", path));
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    throw Error(
        fmt::format("{}: cannot rename the temporary file into place: {}", path, ec.message()));
  }
}

std::uint8_t srgb8_formula(float linear) {
  float v = std::isfinite(linear) ? std::clamp(linear, 0.0f, 1.0f) : 0.0f;
  float s = v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
  return static_cast<std::uint8_t>(std::lround(s * 255.0f));
}

const std::array<float, 255>& srgb8_thresholds() {
  // thresholds[k - 1]: the smallest float in [0, 1] the formula maps to k or more, by bisection
  // over the bit patterns of the non-negative floats (ordered as their values are).
  static const std::array<float, 255> table = [] {
    std::array<float, 255> t{};
    for (unsigned k = 1; k <= 255; ++k) {
      std::uint32_t lo = 0, hi = std::bit_cast<std::uint32_t>(1.0f);  // formula(lo) < k <= (hi)
      while (hi - lo > 1) {
        const std::uint32_t mid = lo + (hi - lo) / 2;
        if (srgb8_formula(std::bit_cast<float>(mid)) >= k)
          hi = mid;
        else
          lo = mid;
      }
      t[k - 1] = std::bit_cast<float>(hi);
    }
    return t;
  }();
  return table;
}

std::uint8_t to_srgb8(float linear) {
  return static_cast<std::uint8_t>(display::oct_srgb8_encode(linear, srgb8_thresholds().data()));
}

namespace {

void png_write_to_string(png_structp png, png_bytep data, png_size_t len) {
  auto* out = static_cast<std::string*>(png_get_io_ptr(png));
  out->append(reinterpret_cast<const char*>(data), len);
}

void png_no_flush(png_structp) {}

void put_u32(std::string& s, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) s.push_back(static_cast<char>((v >> (8 * i)) & 0xffu));
}
void put_f32(std::string& s, float f) {
  std::uint32_t v;
  std::memcpy(&v, &f, 4);
  put_u32(s, v);
}
std::uint32_t get_u32(const unsigned char* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}
float get_f32(const unsigned char* p) {
  std::uint32_t v = get_u32(p);
  float f;
  std::memcpy(&f, &v, 4);
  return f;
}

}  // namespace

std::string encode_png_rgb8(const std::string& path, const std::vector<std::uint8_t>& rgb,
                            std::uint32_t width, std::uint32_t height) {
  if (rgb.size() != static_cast<std::size_t>(width) * height * 3)
    throw Error(
        fmt::format("{}: image has {} bytes, expected {}x{}x3", path, rgb.size(), width, height));
  std::string out;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info) throw Error(fmt::format("{}: libpng initialisation failed", path));
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    throw Error(fmt::format("{}: PNG encoding failed", path));
  }
  png_set_write_fn(png, &out, png_write_to_string, png_no_flush);
  png_set_IHDR(png, info, width, height, 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (std::uint32_t y = 0; y < height; ++y)
    png_write_row(png, const_cast<png_bytep>(rgb.data() + static_cast<std::size_t>(y) * width * 3));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return out;
}

std::string encode_png(const std::string& path, const std::vector<OctPixel>& pixels,
                       std::uint32_t width, std::uint32_t height) {
  if (pixels.size() != static_cast<std::size_t>(width) * height)
    throw Error(
        fmt::format("{}: image has {} pixels, expected {}x{}", path, pixels.size(), width, height));
  std::vector<std::uint8_t> rgb(pixels.size() * 3);
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    rgb[3 * i + 0] = to_srgb8(pixels[i].color.x);
    rgb[3 * i + 1] = to_srgb8(pixels[i].color.y);
    rgb[3 * i + 2] = to_srgb8(pixels[i].color.z);
  }
  return encode_png_rgb8(path, rgb, width, height);
}

void write_png(const std::string& path, const std::vector<OctPixel>& pixels, std::uint32_t width,
               std::uint32_t height) {
  write_file_atomic(path, encode_png(path, pixels, width, height));
}

std::string encode_hits(const std::string& path, const std::vector<OctHit>& hits,
                        std::uint32_t width, std::uint32_t height) {
  if (hits.size() != static_cast<std::size_t>(width) * height)
    throw Error(fmt::format("{}: {} hits, expected {}x{}", path, hits.size(), width, height));
  std::string s = "OCTHITS1";
  s.reserve(16 + hits.size() * 8);
  put_u32(s, width);
  put_u32(s, height);
  for (const auto& h : hits) {
    put_u32(s, static_cast<std::uint32_t>(h.prim));
    put_f32(s, h.t);
  }
  return s;
}

void write_hits(const std::string& path, const std::vector<OctHit>& hits, std::uint32_t width,
                std::uint32_t height) {
  write_file_atomic(path, encode_hits(path, hits, width, height));
}

std::vector<OctHit> read_hits(const std::string& path, std::uint32_t* width,
                              std::uint32_t* height) {
  // The format allows 2^64 entries; the memory budget bounds what is read.
  const std::string s = read_input_file(path, UINT64_MAX, "a hits file");
  const auto* p = reinterpret_cast<const unsigned char*>(s.data());
  if (s.size() < 16 || s.compare(0, 8, "OCTHITS1") != 0)
    throw InputError::at_byte(path, 0, "not a hits file (expected the magic OCTHITS1)");
  const std::uint32_t w = get_u32(p + 8), h = get_u32(p + 12);
  const std::uint64_t n = static_cast<std::uint64_t>(w) * h;
  if (s.size() - 16 != n * 8)
    throw InputError::at_byte(path, 16,
                              fmt::format("header claims {}x{} hits ({} bytes) but {} bytes follow",
                                          w, h, n * 8, s.size() - 16));
  require_memory(fmt::format("reading the {} hits of {}", n, path), n * sizeof(OctHit));
  std::vector<OctHit> hits(n);
  for (std::uint64_t i = 0; i < n; ++i) {
    hits[i].prim = static_cast<std::int32_t>(get_u32(p + 16 + 8 * i));
    hits[i].t = get_f32(p + 20 + 8 * i);
  }
  if (width) *width = w;
  if (height) *height = h;
  return hits;
}

std::string ray_value_problem(const float* v, std::uint64_t i, int& bad) {
  for (int k = 0; k < 8; ++k) {
    bad = k;
    // tmax may be +inf (an unbounded ray); everything else must be finite.
    if (std::isnan(v[k]) || (k != 7 && !std::isfinite(v[k])))
      return fmt::format("ray {} has a NaN or infinite value", i);
    if (k == 7 && v[k] == -INFINITY)
      return fmt::format("ray {} has tmax -inf; tmax must be finite or +inf", i);
  }
  return {};
}

std::vector<OctRay> read_rays(const std::string& path) {
  // A uint32 count of 32-byte rays after the 16-byte header is the most the format allows.
  const std::string s = read_input_file(path, 16 + (std::uint64_t{UINT32_MAX} * 32), "a rays file");
  const auto* p = reinterpret_cast<const unsigned char*>(s.data());
  if (s.size() < 16 || s.compare(0, 8, "OCTRAYS1") != 0)
    throw InputError::at_byte(path, 0, "not a rays file (expected the magic OCTRAYS1)");
  const std::uint32_t n = get_u32(p + 8);
  if (get_u32(p + 12) != 0) throw InputError::at_byte(path, 12, "reserved word must be 0");
  if (s.size() - 16 != static_cast<std::uint64_t>(n) * 32)
    throw InputError::at_byte(path, 16,
                              fmt::format("header claims {} rays ({} bytes) but {} bytes follow", n,
                                          static_cast<std::uint64_t>(n) * 32, s.size() - 16));
  require_memory(fmt::format("reading the {} rays of {}", n, path),
                 static_cast<std::uint64_t>(n) * sizeof(OctRay));
  std::vector<OctRay> rays(n);
  for (std::uint32_t i = 0; i < n; ++i) {
    const unsigned char* r = p + 16 + 32 * static_cast<std::size_t>(i);
    float v[8];
    for (int k = 0; k < 8; ++k) v[k] = get_f32(r + 4 * k);
    int bad = 0;
    const std::string problem = ray_value_problem(v, i, bad);
    if (!problem.empty())
      throw InputError::at_byte(path, 16 + 32 * static_cast<std::int64_t>(i) + 4 * bad, problem);
    rays[i].org_tmin = float4{v[0], v[1], v[2], v[6]};
    rays[i].dir_tmax = float4{v[3], v[4], v[5], v[7]};
  }
  return rays;
}

void write_rays(const std::string& path, const std::vector<OctRay>& rays) {
  std::string s = "OCTRAYS1";
  put_u32(s, static_cast<std::uint32_t>(rays.size()));
  put_u32(s, 0);
  for (const auto& r : rays) {
    for (float f : {r.org_tmin.x, r.org_tmin.y, r.org_tmin.z, r.dir_tmax.x, r.dir_tmax.y,
                    r.dir_tmax.z, r.org_tmin.w, r.dir_tmax.w})
      put_f32(s, f);
  }
  write_file_atomic(path, s);
}

namespace {

// Both comparisons judge what a display shows: colours clamped to [0, 1], a non-finite channel
// read as 0.
double clamp01(double v) { return std::isfinite(v) ? std::clamp(v, 0.0, 1.0) : 0.0; }
std::array<double, 3> clamped(const OctPixel& p) {
  return {clamp01(p.color.x), clamp01(p.color.y), clamp01(p.color.z)};
}
std::array<double, 3> clamped(const std::array<double, 3>& c) {
  return {clamp01(c[0]), clamp01(c[1]), clamp01(c[2])};
}

template <class A, class B>
double psnr_of(const std::vector<A>& a, const std::vector<B>& b, const char* what) {
  if (a.size() != b.size() || a.empty())
    throw Error(fmt::format("{}: images differ in size", what));
  double se = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    // Summed per pixel first, as image_psnr always did, so its values stay bit for bit.
    const auto ca = clamped(a[i]), cb = clamped(b[i]);
    const double dx = ca[0] - cb[0], dy = ca[1] - cb[1], dz = ca[2] - cb[2];
    se += dx * dx + dy * dy + dz * dz;
  }
  const double mse = se / (3.0 * static_cast<double>(a.size()));
  return mse == 0.0 ? INFINITY : 10.0 * std::log10(1.0 / mse);
}

}  // namespace

double image_psnr(const std::vector<OctPixel>& a, const std::vector<OctPixel>& b) {
  return psnr_of(a, b, "image_psnr");
}

double image_psnr_rgb(const std::vector<std::array<double, 3>>& a, const std::vector<OctPixel>& b) {
  return psnr_of(a, b, "image_psnr_rgb");
}

double image_diff_fraction(const std::vector<std::array<double, 3>>& a,
                           const std::vector<OctPixel>& b, double threshold) {
  if (a.size() != b.size() || a.empty()) throw Error("image_diff_fraction: images differ in size");
  std::size_t n = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const auto ca = clamped(a[i]), cb = clamped(b[i]);
    for (int k = 0; k < 3; ++k)
      if (std::fabs(ca[k] - cb[k]) > threshold) {
        ++n;
        break;
      }
  }
  return static_cast<double>(n) / static_cast<double>(a.size());
}

}  // namespace octrace
