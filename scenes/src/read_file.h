// Reading a whole input file into memory, shared by the loaders so that every one of them reports
// a missing or unreadable file the same way.
#pragma once

#include <string>

namespace octrace::scenes_detail {

// The file's bytes; throws InputError(path, 0, ...) when it cannot be opened or read.
std::string read_file(const std::string& path);

// Which loader a path belongs to, from its extension, compared case-insensitively.
enum class FileKind { obj, ply, json, unknown };
FileKind file_kind(const std::string& path);

}  // namespace octrace::scenes_detail
