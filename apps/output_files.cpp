#include "output_files.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include "octrace/error.h"

namespace octrace::cli {

namespace fs = std::filesystem;

bool same_file(const std::string& a, const std::string& b) {
  std::error_code ec;
  if (fs::exists(a, ec) && fs::exists(b, ec)) {
    const bool eq = fs::equivalent(a, b, ec);
    if (!ec) return eq;
  }
  const fs::path ca = fs::weakly_canonical(a, ec);
  if (ec) return fs::absolute(a).lexically_normal() == fs::absolute(b).lexically_normal();
  const fs::path cb = fs::weakly_canonical(b, ec);
  return !ec && ca == cb;
}

OutputFiles::~OutputFiles() {
  for (const auto& o : outputs_)
    if (!o.tmp.empty()) std::remove(o.tmp.c_str());
}

void OutputFiles::add(const std::string& option, const std::string& path) {
  auto fail = [&](const std::string& msg) { throw OptionError(option, "'" + path + "' " + msg); };
  if (path.empty()) throw OptionError(option, "needs a file name");
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0) {
    if (S_ISDIR(st.st_mode)) fail("is a directory; give a file name");
    if (!S_ISREG(st.st_mode)) fail("exists and is not a regular file (a device, FIFO or socket)");
  }
  fs::path dir = fs::path(path).parent_path();
  if (dir.empty()) dir = ".";
  std::error_code ec;
  if (!fs::exists(dir, ec))
    fail("cannot be written: the folder " + dir.string() + " does not exist");
  if (!fs::is_directory(dir, ec)) fail("cannot be written: " + dir.string() + " is not a folder");
  if (::access(dir.c_str(), W_OK | X_OK) != 0)
    fail("cannot be written: the folder " + dir.string() + " is not writable (" +
         std::strerror(errno) + ")");
  for (const auto& o : outputs_)
    if (same_file(o.path, path))
      throw OptionError(option, fmt::format("'{}' is the same file as {} '{}'; each output needs "
                                            "a file of its own",
                                            path, o.option, o.path));
  outputs_.push_back({option, path, {}, false});
}

void OutputFiles::check_not_inputs(const std::vector<std::string>& inputs) const {
  for (const auto& o : outputs_)
    for (const auto& in : inputs)
      if (same_file(o.path, in))
        throw OptionError(o.option, fmt::format("'{}' is an input of this command ({}); writing "
                                                "it would destroy it",
                                                o.path, in));
}

OutputFiles::Output& OutputFiles::find(const std::string& option) {
  for (auto& o : outputs_)
    if (o.option == option) return o;
  throw Error("internal error: no output registered for " + option);
}

void OutputFiles::stage(const std::string& option, const std::string& bytes) {
  Output& o = find(option);
  // A test hook: OCTRACE_TEST_FAIL_OUTPUT=<option> makes staging that output fail, as a full disk
  // would, to show that the outputs staged before it are not committed.
  const char* hook = std::getenv("OCTRACE_TEST_FAIL_OUTPUT");
  const std::string tmp = fmt::format("{}.{}.tmp", o.path, static_cast<long>(::getpid()));
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd < 0)
    throw Error(
        fmt::format("{}: cannot create the temporary {}: {}", o.path, tmp, std::strerror(errno)));
  o.tmp = tmp;
  std::size_t done = 0;
  int err = 0;
  if (hook && option == hook) err = ENOSPC;
  while (!err && done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) err = errno;
    if (n > 0) done += static_cast<std::size_t>(n);
  }
  if (::close(fd) != 0 && !err) err = errno;
  if (err)
    throw Error(fmt::format("{} {}: write failed: {}; no output was written", option, o.path,
                            std::strerror(err)));
  o.staged = true;
}

void OutputFiles::commit() {
  for (const auto& o : outputs_)
    if (!o.staged) throw Error(fmt::format("internal error: {} was never written", o.option));
  for (auto& o : outputs_) {
    std::error_code ec;
    fs::rename(o.tmp, o.path, ec);
    if (ec)
      throw Error(
          fmt::format("{}: cannot rename the temporary file into place: {}", o.path, ec.message()));
    o.tmp.clear();
  }
}

}  // namespace octrace::cli
