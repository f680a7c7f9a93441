// PLY reader (ascii, binary_little_endian, binary_big_endian), written here rather than taken
// from a library so that every malformed file is reported with its line or byte offset.
//
// Elements: `vertex` (x, y, z and the optional normal nx, ny, nz; other properties skipped), `face`
// (the list `vertex_indices` or `vertex_index`, fan-triangulated in order), `tristrips` (a list of
// indices with -1 restarts, alternating winding) and anything else, which is read and discarded so
// that the elements after it stay aligned. A file whose faces and strips give no triangle is a
// point cloud.
#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "octrace/error.h"
#include "octrace/file_io.h"
#include "octrace/scenes.h"
#include "ply_header.h"
#include "read_file.h"

namespace octrace {

namespace {

using namespace ply_detail;

// Whether v fits the declared integer type. Floating-point values always fit: a float32 value too
// large for it becomes infinite, which the callers refuse where the value is used.
bool in_type_range(PlyType t, double v) {
  switch (t) {
    case PlyType::int8:
      return v >= -128.0 && v <= 127.0;
    case PlyType::uint8:
      return v >= 0.0 && v <= 255.0;
    case PlyType::int16:
      return v >= -32768.0 && v <= 32767.0;
    case PlyType::uint16:
      return v >= 0.0 && v <= 65535.0;
    case PlyType::int32:
      return v >= -2147483648.0 && v <= 2147483647.0;
    case PlyType::uint32:
      return v >= 0.0 && v <= 4294967295.0;
    case PlyType::float32:
    case PlyType::float64:
      return true;
  }
  return true;
}

const char* type_name(PlyType t) {
  switch (t) {
    case PlyType::int8:
      return "char";
    case PlyType::uint8:
      return "uchar";
    case PlyType::int16:
      return "short";
    case PlyType::uint16:
      return "ushort";
    case PlyType::int32:
      return "int";
    case PlyType::uint32:
      return "uint";
    case PlyType::float32:
      return "float";
    case PlyType::float64:
      return "double";
  }
  return "?";
}

// Values of an ascii body: one element instance per line, separated by blanks.
class AsciiReader {
 public:
  AsciiReader(const std::string& path, const std::string& bytes, const Header& h)
      : path_(path),
        data_(bytes.data()),
        pos_(h.body_offset),
        end_(bytes.size()),
        line_(h.body_line - 1) {}

  // Moves to the next non-blank line; false at the end of the file.
  bool begin_instance() {
    while (pos_ < end_) {
      const char* nl = static_cast<const char*>(std::memchr(data_ + pos_, '\n', end_ - pos_));
      const std::size_t eol = nl ? static_cast<std::size_t>(nl - data_) : end_;
      cur_ = pos_;
      line_end_ = eol;
      pos_ = eol < end_ ? eol + 1 : end_;
      ++line_;
      skip_blanks();
      if (cur_ < line_end_) return true;
    }
    return false;
  }

  void end_instance(const Element& e) {
    skip_blanks();
    if (cur_ < line_end_)
      fail("element '" + e.name + "' has more values on this line than its " +
           std::to_string(e.props.size()) + " properties");
  }

  double real(PlyType t, const char* what) {
    const std::string_view tok = token(what);
    // from_chars takes no leading '+', which some writers emit.
    const char* first = tok.data() + (tok.size() > 1 && tok[0] == '+' ? 1 : 0);
    double v = 0.0;
    const auto [p, ec] = std::from_chars(first, tok.data() + tok.size(), v);
    if (p != tok.data() + tok.size() || (ec != std::errc() && ec != std::errc::result_out_of_range))
      fail(std::string("cannot parse ") + what + " '" + std::string(tok) + "' as a number");
    // Out of range leaves v untouched; strtod gives the overflowed infinity or underflowed zero.
    if (ec == std::errc::result_out_of_range) v = std::strtod(std::string(tok).c_str(), nullptr);
    if (!is_float(t) && v != std::floor(v))
      fail(std::string(what) + " '" + std::string(tok) +
           "' is not an integer as its type requires");
    // A binary file cannot hold a value outside its type; an ascii one must not either.
    if (!in_type_range(t, v))
      fail(std::string(what) + " '" + std::string(tok) + "' is outside the range of its type " +
           type_name(t));
    return v;
  }

  std::int64_t integer(PlyType t, const char* what) {
    const std::string_view tok = token(what);
    std::int64_t v = 0;
    const auto [p, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), v);
    if (ec == std::errc() && p == tok.data() + tok.size()) {
      if (!in_type_range(t, static_cast<double>(v)))
        fail(std::string(what) + " '" + std::string(tok) + "' is outside the range of its type " +
             type_name(t));
      return v;
    }
    // Some writers print integer-valued floats ("3.0"); accept them when they are exact.
    const double d = real(PlyType::float64, what);
    if (!is_float(t) || d != std::floor(d) || std::abs(d) > 9.0e15)
      fail(std::string(what) + " '" + std::string(tok) + "' is not an integer");
    return static_cast<std::int64_t>(d);
  }

  const std::string& path() const { return path_; }
  [[noreturn]] void fail(const std::string& msg) const { throw InputError(path_, line_, msg); }
  // A problem with the instance as a whole: its line.
  [[noreturn]] void fail_instance(const std::string& msg) const { fail(msg); }
  [[noreturn]] void fail_eof(const Element& e, std::uint64_t done) const {
    throw InputError(path_, line_,
                     "unexpected end of file: element '" + e.name + "' has " +
                         std::to_string(done) + " of the " + std::to_string(e.count) +
                         " instances declared on line " + std::to_string(e.header_line));
  }

 private:
  void skip_blanks() {
    while (cur_ < line_end_ && (data_[cur_] == ' ' || data_[cur_] == '\t' || data_[cur_] == '\r'))
      ++cur_;
  }
  std::string_view token(const char* what) {
    skip_blanks();
    if (cur_ >= line_end_) fail(std::string("line ends before ") + what);
    const std::size_t start = cur_;
    while (cur_ < line_end_ && data_[cur_] != ' ' && data_[cur_] != '\t' && data_[cur_] != '\r')
      ++cur_;
    return {data_ + start, cur_ - start};
  }

  const std::string& path_;
  const char* data_;
  std::size_t pos_, end_;
  std::size_t cur_ = 0, line_end_ = 0;
  std::int64_t line_;
};

// Values of a binary body in either byte order, every read bounds-checked.
class BinaryReader {
 public:
  BinaryReader(const std::string& path, const std::string& bytes, const Header& h)
      : path_(path),
        data_(bytes.data()),
        pos_(h.body_offset),
        end_(bytes.size()),
        swap_(h.format == (std::endian::native == std::endian::little ? Format::binary_be
                                                                      : Format::binary_le)) {}

  bool begin_instance() {
    instance_at_ = pos_;
    return true;
  }
  void end_instance(const Element&) {}

  double real(PlyType t, const char*) {
    value_at_ = pos_;
    switch (t) {
      case PlyType::int8:
        return static_cast<std::int8_t>(raw<std::uint8_t>());
      case PlyType::uint8:
        return raw<std::uint8_t>();
      case PlyType::int16:
        return static_cast<std::int16_t>(raw<std::uint16_t>());
      case PlyType::uint16:
        return raw<std::uint16_t>();
      case PlyType::int32:
        return static_cast<std::int32_t>(raw<std::uint32_t>());
      case PlyType::uint32:
        return raw<std::uint32_t>();
      case PlyType::float32:
        return std::bit_cast<float>(raw<std::uint32_t>());
      case PlyType::float64:
        return std::bit_cast<double>(raw<std::uint64_t>());
    }
    return 0.0;
  }

  std::int64_t integer(PlyType t, const char* what) {
    const double d = real(t, what);
    if (!(d == std::floor(d)) || std::abs(d) > 9.0e15)
      fail(std::string(what) + " is not an integer");
    return static_cast<std::int64_t>(d);
  }

  // Skips `n` bytes of a fixed-size element in one step.
  void skip(std::size_t n, const Element& e) {
    if (n > end_ - pos_) fail_truncated(e, n);
    pos_ += n;
  }

  std::size_t offset() const { return pos_; }
  const std::string& path() const { return path_; }
  void set_element(const Element* e) { element_ = e; }

  // Reports the offset where the offending value starts.
  [[noreturn]] void fail(const std::string& msg) const {
    throw InputError::at_byte(path_, value_at_, msg);
  }
  [[noreturn]] void fail_eof(const Element& e, std::uint64_t) const { fail_truncated(e, 1); }
  // A problem with the instance as a whole: the offset where it starts.
  [[noreturn]] void fail_instance(const std::string& msg) const {
    throw InputError::at_byte(path_, instance_at_, msg);
  }

 private:
  template <class U>
  U raw() {
    if (sizeof(U) > end_ - pos_) fail_truncated(*element_, sizeof(U));
    U v;
    std::memcpy(&v, data_ + pos_, sizeof(U));
    pos_ += sizeof(U);
    if (swap_) {
      if constexpr (sizeof(U) == 2) v = __builtin_bswap16(v);
      if constexpr (sizeof(U) == 4) v = __builtin_bswap32(v);
      if constexpr (sizeof(U) == 8) v = __builtin_bswap64(v);
    }
    return v;
  }

  [[noreturn]] void fail_truncated(const Element& e, std::size_t need) const {
    throw InputError::at_byte(path_, pos_,
                              "truncated binary body: element '" + e.name + "' needs " +
                                  std::to_string(need) + " more bytes but the file ends at byte " +
                                  std::to_string(end_));
  }

  const std::string& path_;
  const char* data_;
  std::size_t pos_, end_;
  bool swap_;
  std::size_t value_at_ = 0;
  std::size_t instance_at_ = 0;
  const Element* element_ = nullptr;
};

// A byte count computed in double: exact below 2^53, in scientific notation above (a count
// beyond 2^64 cannot be converted to an integer at all).
std::string byte_count(double n) {
  if (n < 9007199254740992.0) return std::to_string(static_cast<std::uint64_t>(n));
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", n);
  return buf;
}

// The smallest body the header implies, to refuse a header that promises more data than the file
// holds before anything is allocated for it.
void check_binary_size(const std::string& path, const Header& h, std::size_t file_size) {
  const std::size_t available = file_size - h.body_offset;
  double need = 0.0;  // double: counts times sizes may overflow 64 bits in a hostile header
  for (const auto& e : h.elements) {
    double per = 0.0;
    for (const auto& p : e.props)
      per += static_cast<double>(type_size(p.is_list ? p.count_type : p.type));
    need += per * static_cast<double>(e.count);
  }
  if (need > static_cast<double>(available))
    throw InputError::at_byte(path, static_cast<std::int64_t>(h.body_offset),
                              "header declares at least " + byte_count(need) +
                                  " bytes of element data but the file holds only " +
                                  std::to_string(available) + " after the header");
}

struct MeshData {
  std::vector<glm::vec3> vertices;
  std::vector<glm::vec3> normals;  // one per vertex when the vertex element has nx, ny, nz
  std::vector<Triangle> triangles;
};

template <class Reader>
void read_body(Reader& r, const Header& h, std::size_t body_bytes, MeshData& out) {
  std::uint64_t vertex_count = 0;
  for (const auto& e : h.elements)
    if (e.role == Role::vertex) vertex_count = e.count;
  std::vector<std::int64_t> list;

  for (const auto& e : h.elements) {
    // An element without properties has no data, not even blank lines.
    if (e.props.empty()) continue;
    if constexpr (std::is_same_v<Reader, BinaryReader>) r.set_element(&e);
    // Reserve no more than the body could hold, so a lying header cannot force a huge allocation:
    // an instance takes at least one byte per value in binary (a list at least its count) and two
    // in ascii (a digit and a blank). What is reserved must fit the memory budget.
    std::uint64_t min_instance = 0;
    for (const auto& p : e.props)
      min_instance +=
          std::is_same_v<Reader, BinaryReader> ? type_size(p.is_list ? p.count_type : p.type) : 2;
    const std::uint64_t plausible =
        std::min<std::uint64_t>(e.count, body_bytes / std::max<std::uint64_t>(min_instance, 1) + 1);
    if (e.role == Role::vertex || e.role == Role::face)
      require_memory(
          r.path() + ": the " + std::to_string(plausible) + " instances of element '" + e.name +
              "'",
          plausible * (e.role == Role::vertex ? 2 * sizeof(glm::vec3) : sizeof(Triangle)));
    if (e.role == Role::vertex) out.vertices.reserve(plausible);
    const bool with_normals = e.role == Role::vertex && e.nxyz[0] >= 0;
    if (with_normals) out.normals.reserve(plausible);
    if (e.role == Role::face) out.triangles.reserve(out.triangles.size() + plausible);

    if constexpr (std::is_same_v<Reader, BinaryReader>) {
      // Elements of scalars only that we do not use are skipped as one block.
      if (e.role == Role::other &&
          std::none_of(e.props.begin(), e.props.end(), [](auto& p) { return p.is_list; })) {
        std::size_t stride = 0;
        for (const auto& p : e.props) stride += type_size(p.type);
        r.skip(stride * e.count, e);
        continue;
      }
    }

    for (std::uint64_t n = 0; n < e.count; ++n) {
      if (!r.begin_instance()) r.fail_eof(e, n);
      glm::vec3 xyz(0.0f);
      glm::dvec3 normal(0.0);
      for (int pi = 0; pi < static_cast<int>(e.props.size()); ++pi) {
        const Property& p = e.props[pi];
        if (!p.is_list) {
          const double v = r.real(p.type, "a value");
          for (int a = 0; a < 3; ++a) {
            if (pi == e.xyz[a]) {
              const auto f = static_cast<float>(v);
              if (!std::isfinite(f))
                r.fail("vertex " + std::to_string(n) + " has a non-finite " + "xyz"[a] +
                       " coordinate");
              xyz[a] = f;
            }
            if (pi == e.nxyz[a]) {
              const auto f = static_cast<float>(v);
              if (!std::isfinite(f))
                r.fail("vertex " + std::to_string(n) + " has a non-finite normal component n" +
                       "xyz"[a]);
              normal[a] = f;
            }
          }
          continue;
        }
        const std::int64_t count = r.integer(p.count_type, "a list count");
        if (count < 0) r.fail("negative list count " + std::to_string(count));
        if (pi != e.indices) {
          for (std::int64_t k = 0; k < count; ++k) r.real(p.type, "a list value");
          continue;
        }
        list.clear();
        for (std::int64_t k = 0; k < count; ++k) {
          const std::int64_t idx = r.integer(p.type, "a vertex index");
          const bool restart = e.role == Role::strips && idx == -1;
          if (!restart && (idx < 0 || static_cast<std::uint64_t>(idx) >= vertex_count))
            r.fail(e.name + " " + std::to_string(n) + ": vertex index " + std::to_string(idx) +
                   " out of range (the file has " + std::to_string(vertex_count) + " vertices)");
          list.push_back(idx);
        }
        if (e.role == Role::face) {
          if (count < 3)
            r.fail("face " + std::to_string(n) + " has " + std::to_string(count) +
                   " vertices, fewer than 3");
          for (std::int64_t k = 1; k + 1 < count; ++k)
            out.triangles.push_back(
                Triangle{{static_cast<std::uint32_t>(list[0]), static_cast<std::uint32_t>(list[k]),
                          static_cast<std::uint32_t>(list[k + 1])},
                         0});
        } else {
          // Each run between restarts is a strip; every second triangle is flipped so all keep
          // the first one's winding. Triangles repeating a vertex are the stitches strippers
          // insert between runs, not surface, and are dropped.
          std::size_t run = 0;
          for (std::size_t k = 0; k < list.size(); ++k) {
            if (list[k] == -1) {
              run = 0;
              continue;
            }
            if (++run < 3) continue;
            auto a = static_cast<std::uint32_t>(list[k - 2]),
                 b = static_cast<std::uint32_t>(list[k - 1]),
                 c = static_cast<std::uint32_t>(list[k]);
            if ((run - 3) % 2 == 1) std::swap(a, b);
            if (a == b || b == c || a == c) continue;
            out.triangles.push_back(Triangle{{a, b, c}, 0});
          }
        }
      }
      if (e.role == Role::vertex) out.vertices.push_back(xyz);
      if (with_normals) {
        // Stored unit length; double keeps a tiny but valid normal from underflowing.
        if (!(glm::length(normal) > 0.0))
          r.fail_instance("vertex " + std::to_string(n) + " has a zero-length normal");
        out.normals.emplace_back(glm::normalize(normal));
      }
      r.end_instance(e);
    }
  }
}

}  // namespace

Scene load_ply(const std::string& path, const PlyOptions& opts) {
  if (!(opts.point_radius >= 0.0f) || !std::isfinite(opts.point_radius))
    throw Error("PLY point radius must be a finite value >= 0, got " +
                std::to_string(opts.point_radius));
  const std::string bytes = scenes_detail::read_file(path, UINT64_MAX, "a PLY file");
  const Header header = parse_header(path, bytes);
  MeshData mesh;
  const std::size_t body_bytes = bytes.size() - header.body_offset;
  if (header.format == Format::ascii) {
    AsciiReader reader(path, bytes, header);
    read_body(reader, header, body_bytes, mesh);
  } else {
    check_binary_size(path, header, bytes.size());
    BinaryReader reader(path, bytes, header);
    read_body(reader, header, body_bytes, mesh);
  }

  if (mesh.vertices.empty()) throw InputError(path, 0, "PLY file has no vertices");

  Scene scene;
  scene.source = path;
  scene.input_files.push_back(path);
  const std::uint32_t material = scene.add_material(Material{});
  if (!mesh.triangles.empty()) {
    scene.vertices = std::move(mesh.vertices);
    scene.triangles = std::move(mesh.triangles);
    // PLY normals belong to vertices, so each corner uses its vertex's normal.
    const bool smooth = !mesh.normals.empty();
    scene.normals = std::move(mesh.normals);
    for (auto& t : scene.triangles) {
      t.material = material;
      if (smooth)
        for (int k = 0; k < 3; ++k) t.n[k] = t.v[k];
    }
  } else {
    // A point cloud's spheres have their own exact normals; vertex normals are not needed.
    float radius = opts.point_radius;
    if (radius == 0.0f) {
      Bounds b;
      for (const auto& v : mesh.vertices) b.grow(v);
      radius = 0.005f * glm::length(b.hi - b.lo);
      // A cloud of one point, or of coincident points, has no extent to scale from.
      if (!(radius > 0.0f)) radius = 0.5f;
    }
    scene.spheres.reserve(mesh.vertices.size());
    for (const auto& v : mesh.vertices) scene.spheres.push_back(Sphere{v, radius, material});
  }
  scene.validate();
  return scene;
}

Scene load_ply(const std::string& path) { return load_ply(path, PlyOptions{}); }

}  // namespace octrace
