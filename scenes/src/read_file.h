// Reading a whole input file into memory, shared by the loaders so that every one of them reports
// a missing, unreadable, non-regular or oversized file the same way (octrace/file_io.h).
#pragma once

#include <cstdint>
#include <string>

namespace octrace::scenes_detail {

// The largest JSON scene and MTL file read: both are small text that names its meshes and
// textures by file, so anything near this size is not one of them (a device, a wrong file).
inline constexpr std::uint64_t kMaxSceneTextBytes = std::uint64_t{64} << 20;

// The file's bytes; throws InputError(path, 0, ...) when it cannot be opened or read, is not a
// regular file or is larger than max_bytes (`what` names the format in that message), and
// ResourceError when it does not fit the memory budget.
std::string read_file(const std::string& path, std::uint64_t max_bytes, const char* what);

// Which loader a path belongs to, from its extension, compared case-insensitively.
enum class FileKind { obj, ply, json, unknown };
FileKind file_kind(const std::string& path);

}  // namespace octrace::scenes_detail
