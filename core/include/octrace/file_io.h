// Reading input files safely and the process-wide memory budget. Every reader of user input goes
// through read_input_file, so that a FIFO, a device or a directory is refused before it is opened
// and no read is larger than the format allows; every large host allocation is checked first
// with require_memory (docs/reliability.md).
#pragma once

#include <cstdint>
#include <string>

namespace octrace {

// The whole file. Throws InputError(path, 0, ...) when it is missing, not a regular file (a
// directory, FIFO, socket or device: refused before it is opened, so a FIFO cannot hang the
// reader), unreadable, or larger than max_bytes, which is named with `what` ("a JSON scene") in
// the message. A file that grows while it is read is read only up to the size it had when opened.
std::string read_input_file(const std::string& path, std::uint64_t max_bytes, const char* what);

// Why `path` is not a regular file ("is a directory", "is a FIFO", ...); empty when it is one.
// Follows symbolic links. "not found" for a missing file.
std::string not_regular_file_reason(const std::string& path);

// The memory budget in bytes (--max-memory-mb). Defaults to default_memory_budget().
std::uint64_t memory_budget();
void set_memory_budget(std::uint64_t bytes);
// Half the physical memory, or 8 GiB when that cannot be determined.
std::uint64_t default_memory_budget();
// Throws ResourceError naming `what`, the bytes it needs and the budget when bytes > budget.
void require_memory(const std::string& what, std::uint64_t bytes);

}  // namespace octrace
