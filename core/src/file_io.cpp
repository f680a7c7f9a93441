#include "octrace/file_io.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>

#include "octrace/error.h"

namespace octrace {

namespace {

std::string kind_of(mode_t mode) {
  if (S_ISDIR(mode)) return "is a directory, not a file";
  if (S_ISFIFO(mode)) return "is a FIFO (named pipe), not a regular file";
  if (S_ISCHR(mode)) return "is a character device, not a regular file";
  if (S_ISBLK(mode)) return "is a block device, not a regular file";
  if (S_ISSOCK(mode)) return "is a socket, not a regular file";
  if (!S_ISREG(mode)) return "is not a regular file";
  return {};
}

std::string mib(std::uint64_t bytes) {
  return fmt::format("{:.1f} MiB", static_cast<double>(bytes) / (1024.0 * 1024.0));
}

std::atomic<std::uint64_t> g_budget{0};  // 0: not set yet, use the default

}  // namespace

std::string not_regular_file_reason(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    return errno == ENOENT ? std::string("file not found")
                           : std::string("cannot open file: ") + std::strerror(errno);
  return kind_of(st.st_mode);
}

std::string read_input_file(const std::string& path, std::uint64_t max_bytes, const char* what) {
  // stat first: opening a FIFO for reading blocks until a writer appears.
  const std::string reason = not_regular_file_reason(path);
  if (!reason.empty()) throw InputError(path, 0, reason);
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) throw InputError(path, 0, std::string("cannot open file: ") + std::strerror(errno));
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0)
    throw InputError(path, 0, std::string("cannot stat file: ") + std::strerror(errno));
  // The path may have been swapped for something else between stat and open.
  if (const std::string r = kind_of(st.st_mode); !r.empty()) throw InputError(path, 0, r);
  const auto size = static_cast<std::uint64_t>(st.st_size);
  if (size > max_bytes)
    throw InputError(path, 0,
                     fmt::format("is {} ({} bytes), more than the {} that {} may be (raise "
                                 "--max-memory-mb if the file is genuine)",
                                 mib(size), size, mib(max_bytes), what));
  require_memory(fmt::format("reading {}", path), size);
  std::string bytes(static_cast<std::size_t>(size), '\0');
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::read(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw InputError(path, 0, std::string("read failed: ") + std::strerror(errno));
    if (n == 0) break;
    done += static_cast<std::size_t>(n);
  }
  if (done != bytes.size())
    throw InputError(path, 0,
                     fmt::format("the file shrank while it was read ({} of {} bytes)", done, size));
  return bytes;
}

std::uint64_t default_memory_budget() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGE_SIZE);
  if (pages <= 0 || page <= 0) return std::uint64_t{8192} << 20;
  return static_cast<std::uint64_t>(pages) * static_cast<std::uint64_t>(page) / 2;
}

std::uint64_t memory_budget() {
  const std::uint64_t b = g_budget.load();
  if (b) return b;
  // Asked once: sysconf(_SC_PHYS_PAGES) is a system call (sysinfo), 2 to 3 us on the development
  // VM, which a 36-triangle scene's whole build (13 us) paid for each check.
  static const std::uint64_t physical_half = default_memory_budget();
  return physical_half;
}

void set_memory_budget(std::uint64_t bytes) { g_budget.store(bytes ? bytes : 1); }

void require_memory(const std::string& what, std::uint64_t bytes) {
  const std::uint64_t budget = memory_budget();
  if (bytes > budget)
    throw ResourceError(
        fmt::format("{} needs {} ({} bytes), more than the memory budget of {} "
                    "(--max-memory-mb)",
                    what, mib(bytes), bytes, mib(budget)));
}

}  // namespace octrace
