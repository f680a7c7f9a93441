#include "ply_header.h"

#include <charconv>
#include <string>

#include "octrace/error.h"

namespace octrace::ply_detail {

namespace {

bool parse_type(std::string_view name, PlyType& type) {
  struct Alias {
    std::string_view name;
    PlyType type;
  };
  static constexpr Alias aliases[] = {
      {"char", PlyType::int8},      {"int8", PlyType::int8},       {"uchar", PlyType::uint8},
      {"uint8", PlyType::uint8},    {"short", PlyType::int16},     {"int16", PlyType::int16},
      {"ushort", PlyType::uint16},  {"uint16", PlyType::uint16},   {"int", PlyType::int32},
      {"int32", PlyType::int32},    {"uint", PlyType::uint32},     {"uint32", PlyType::uint32},
      {"float", PlyType::float32},  {"float32", PlyType::float32}, {"double", PlyType::float64},
      {"float64", PlyType::float64}};
  for (const auto& a : aliases) {
    if (a.name == name) {
      type = a.type;
      return true;
    }
  }
  return false;
}

std::vector<std::string_view> split_words(std::string_view line) {
  std::vector<std::string_view> words;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    if (i > start) words.push_back(line.substr(start, i - start));
  }
  return words;
}

bool parse_count(std::string_view s, std::uint64_t& value) {
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  return ec == std::errc() && end == s.data() + s.size();
}

}  // namespace

std::size_t type_size(PlyType t) {
  switch (t) {
    case PlyType::int8:
    case PlyType::uint8:
      return 1;
    case PlyType::int16:
    case PlyType::uint16:
      return 2;
    case PlyType::int32:
    case PlyType::uint32:
    case PlyType::float32:
      return 4;
    case PlyType::float64:
      return 8;
  }
  return 0;
}

Header parse_header(const std::string& path, const std::string& bytes) {
  Header header;
  std::size_t pos = 0;
  std::int64_t line_no = 0;
  bool have_format = false;
  bool ended = false;
  while (pos < bytes.size() && !ended) {
    std::size_t eol = bytes.find('\n', pos);
    if (eol == std::string::npos) eol = bytes.size();
    std::string_view line(bytes.data() + pos, eol - pos);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    ++line_no;
    pos = std::min(eol + 1, bytes.size());
    const auto words = split_words(line);
    auto fail = [&](const std::string& msg) { throw InputError(path, line_no, msg); };
    if (line_no == 1) {
      if (words.size() != 1 || words[0] != "ply")
        fail("not a PLY file: the first line must be 'ply'");
      continue;
    }
    if (words.empty()) continue;
    const std::string_view key = words[0];
    if (key == "comment" || key == "obj_info") continue;
    if (key == "format") {
      if (words.size() != 3) fail("malformed format line, expected 'format <type> 1.0'");
      if (words[1] == "ascii")
        header.format = Format::ascii;
      else if (words[1] == "binary_little_endian")
        header.format = Format::binary_le;
      else if (words[1] == "binary_big_endian")
        header.format = Format::binary_be;
      else
        fail("unknown PLY format '" + std::string(words[1]) + "'");
      if (words[2] != "1.0" && words[2] != "1")
        fail("unsupported PLY version '" + std::string(words[2]) + "'");
      have_format = true;
    } else if (key == "element") {
      Element e;
      if (words.size() != 3 || !parse_count(words[2], e.count))
        fail("malformed element line, expected 'element <name> <count>'");
      e.name = std::string(words[1]);
      e.header_line = line_no;
      for (const auto& other : header.elements)
        if (other.name == e.name) fail("element '" + e.name + "' is declared twice");
      header.elements.push_back(std::move(e));
    } else if (key == "property") {
      if (header.elements.empty()) fail("property before any element");
      Property p;
      if (words.size() >= 2 && words[1] == "list") {
        if (words.size() != 5)
          fail("malformed list property, expected 'property list <count type> <type> <name>'");
        p.is_list = true;
        if (!parse_type(words[2], p.count_type))
          fail("unknown property type '" + std::string(words[2]) + "'");
        if (!parse_type(words[3], p.type))
          fail("unknown property type '" + std::string(words[3]) + "'");
        p.name = std::string(words[4]);
      } else {
        if (words.size() != 3) fail("malformed property, expected 'property <type> <name>'");
        if (!parse_type(words[1], p.type))
          fail("unknown property type '" + std::string(words[1]) + "'");
        p.name = std::string(words[2]);
      }
      // A second x (or vertex_indices) would make which one is used an accident of the reader.
      for (const auto& other : header.elements.back().props)
        if (other.name == p.name)
          fail("property '" + p.name + "' of element '" + header.elements.back().name +
               "' is declared twice");
      header.elements.back().props.push_back(std::move(p));
    } else if (key == "end_header") {
      ended = true;
    } else {
      fail("unknown header keyword '" + std::string(key) + "'");
    }
  }
  if (!ended) throw InputError(path, line_no, "PLY header has no end_header line");
  if (!have_format) throw InputError(path, line_no, "PLY header has no format line");
  header.body_offset = pos;
  header.body_line = line_no + 1;

  for (auto& e : header.elements) {
    auto fail = [&](const std::string& msg) { throw InputError(path, e.header_line, msg); };
    if (e.name == "vertex")
      e.role = Role::vertex;
    else if (e.name == "face")
      e.role = Role::face;
    else if (e.name == "tristrips")
      e.role = Role::strips;
    for (int i = 0; i < static_cast<int>(e.props.size()); ++i) {
      const Property& p = e.props[i];
      if (e.role == Role::vertex && !p.is_list) {
        if (p.name == "x") e.xyz[0] = i;
        if (p.name == "y") e.xyz[1] = i;
        if (p.name == "z") e.xyz[2] = i;
        for (int a = 0; a < 3; ++a) {
          if (p.name != std::string("n") + "xyz"[a]) continue;
          if (!is_float(p.type))
            fail("vertex property " + p.name + " (a normal component) must be float or double");
          e.nxyz[a] = i;
        }
      }
      if ((e.role == Role::face || e.role == Role::strips) && p.is_list &&
          (p.name == "vertex_indices" || p.name == "vertex_index") && e.indices < 0) {
        if (is_float(p.type))
          fail("element '" + e.name + "': vertex indices must have an integer type");
        e.indices = i;
      }
    }
    if (e.role == Role::vertex && (e.xyz[0] < 0 || e.xyz[1] < 0 || e.xyz[2] < 0))
      fail("vertex element needs scalar properties x, y and z");
    const int normal_parts = (e.nxyz[0] >= 0) + (e.nxyz[1] >= 0) + (e.nxyz[2] >= 0);
    if (normal_parts != 0 && normal_parts != 3)
      fail("vertex element has " + std::to_string(normal_parts) +
           " of the normal properties nx, ny, nz; a normal needs all three");
    if ((e.role == Role::face || e.role == Role::strips) && e.indices < 0)
      fail("element '" + e.name + "' has no list property vertex_indices");
  }
  return header;
}

}  // namespace octrace::ply_detail
