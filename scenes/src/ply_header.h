// The PLY header (ascii, binary_little_endian, binary_big_endian): property types, elements and
// their roles, parsed with the line of every error. The body is read by ply_loader.cpp. Private to
// scenes/src.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace octrace::ply_detail {

enum class PlyType { int8, uint8, int16, uint16, int32, uint32, float32, float64 };

std::size_t type_size(PlyType t);
inline bool is_float(PlyType t) { return t == PlyType::float32 || t == PlyType::float64; }

enum class Role { vertex, face, strips, other };

struct Property {
  std::string name;
  PlyType type = PlyType::float32;
  bool is_list = false;
  PlyType count_type = PlyType::uint8;
};

struct Element {
  std::string name;
  std::uint64_t count = 0;
  std::int64_t header_line = 0;
  std::vector<Property> props;
  Role role = Role::other;
  int xyz[3] = {-1, -1, -1};   // property indices of x, y, z for the vertex element
  int nxyz[3] = {-1, -1, -1};  // property indices of nx, ny, nz, or -1 without normals
  int indices = -1;            // property index of the index list for faces and strips
};

enum class Format { ascii, binary_le, binary_be };

struct Header {
  Format format = Format::ascii;
  std::vector<Element> elements;
  std::size_t body_offset = 0;  // first byte after the end_header line
  std::int64_t body_line = 0;   // line number of the first body line (ascii)
};

// Parses everything up to end_header; throws InputError naming path and line.
Header parse_header(const std::string& path, const std::string& bytes);

}  // namespace octrace::ply_detail
