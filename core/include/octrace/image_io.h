// Output files, each written atomically (a temporary beside the target, then rename).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "octrace/kernel_types.h"

namespace octrace {

// Writes `bytes` to `path` atomically; throws Error naming the path on failure.
void write_file_atomic(const std::string& path, const std::string& bytes);

// One linear colour channel as the 8-bit sRGB value the PNG stores (clamped to [0, 1]; NaN and
// infinities give 0). The viewer shows the same bytes.
// A search in srgb8_thresholds() through the encoding the CUDA display kernel shares
// (core/kernel/display/srgb8.h), equal to srgb8_formula for every float (tests/test_srgb8.cpp).
std::uint8_t to_srgb8(float linear);

// The definition: the sRGB transfer function of the clamped value, times 255, rounded.
std::uint8_t srgb8_formula(float linear);
// Element k - 1: the smallest linear value srgb8_formula maps to k or more (k = 1 .. 255), the
// table oct_srgb8_encode searches; computed once from the formula.
const std::array<float, 255>& srgb8_thresholds();

// 8-bit sRGB PNG from linear rgb pixels (clamped).
void write_png(const std::string& path, const std::vector<OctPixel>& pixels, std::uint32_t width,
               std::uint32_t height);

// The PNG bytes write_png writes; `path` only names the image in messages.
std::string encode_png(const std::string& path, const std::vector<OctPixel>& pixels,
                       std::uint32_t width, std::uint32_t height);

// The same from 8-bit sRGB bytes, three per pixel, rows top first (the viewer's window capture).
std::string encode_png_rgb8(const std::string& path, const std::vector<std::uint8_t>& rgb,
                            std::uint32_t width, std::uint32_t height);

// Hits file (docs/file-formats.md): "OCTHITS1", uint32 width, uint32 height, then per entry int32
// prim and float32 t, little endian.
void write_hits(const std::string& path, const std::vector<OctHit>& hits, std::uint32_t width,
                std::uint32_t height);
// The bytes write_hits writes.
std::string encode_hits(const std::string& path, const std::vector<OctHit>& hits,
                        std::uint32_t width, std::uint32_t height);
std::vector<OctHit> read_hits(const std::string& path, std::uint32_t* width, std::uint32_t* height);

// Rays file: "OCTRAYS1", uint32 count, uint32 0, then per ray float32 ox oy oz dx dy dz tmin tmax.
std::vector<OctRay> read_rays(const std::string& path);
// Why the 8 floats ox oy oz dx dy dz tmin tmax of ray i are not a ray (NaN, an infinity other than
// tmax = +inf), with `bad` set to the offending component; empty when they are one.
std::string ray_value_problem(const float* v, std::uint64_t i, int& bad);
void write_rays(const std::string& path, const std::vector<OctRay>& rays);

// PSNR in dB between two images' colours after clamping to [0, 1]; infinity when identical.
double image_psnr(const std::vector<OctPixel>& a, const std::vector<OctPixel>& b);

// The same between a double image (the reference's, reference_image.h) and a kernel image.
double image_psnr_rgb(const std::vector<std::array<double, 3>>& a, const std::vector<OctPixel>& b);

// Fraction of pixels with some channel differing by more than `threshold` after the same
// clamping; throws Error when the sizes differ or the images are empty.
double image_diff_fraction(const std::vector<std::array<double, 3>>& a,
                           const std::vector<OctPixel>& b, double threshold);

}  // namespace octrace
