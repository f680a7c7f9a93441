#include "read_file.h"

#include <cctype>
#include <filesystem>

#include "octrace/file_io.h"

namespace octrace::scenes_detail {

std::string read_file(const std::string& path, std::uint64_t max_bytes, const char* what) {
  return read_input_file(path, max_bytes, what);
}

FileKind file_kind(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".obj") return FileKind::obj;
  if (ext == ".ply") return FileKind::ply;
  if (ext == ".json") return FileKind::json;
  return FileKind::unknown;
}

}  // namespace octrace::scenes_detail
