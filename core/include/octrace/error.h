// Errors a user can act on. Every failure the tool reports is one of these, caught in main() and
// printed with a non-zero exit.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

namespace octrace {

/// Generic error with a complete, user-facing message.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Bad input data: names the file and the line (text formats) or byte offset (binary formats).
/// Use line = 0 and byte_offset = -1 when neither applies.
class InputError : public Error {
 public:
  /// "file:line: what" (line > 0) or "file: what".
  InputError(const std::string& file, std::int64_t line, const std::string& what)
      : Error(where(file, line) + what) {}
  /// "file: byte offset: what", for binary formats.
  static InputError at_byte(const std::string& file, std::int64_t offset, const std::string& what) {
    return InputError(file, 0, "byte " + std::to_string(offset) + ": " + what);
  }

 private:
  static std::string where(const std::string& file, std::int64_t line) {
    std::string s = file;
    if (line > 0) s.append(":").append(std::to_string(line));
    s.append(": ");
    return s;
  }
};

/// A command-line option with an impossible value: names the option.
class OptionError : public Error {
 public:
  /// "option: what", e.g. "--layout: unknown layout ...".
  OptionError(const std::string& option, const std::string& what) : Error(option + ": " + what) {}
};

/// A resource limit a run would exceed (the memory budget of --max-memory-mb, a file larger than
/// its format allows): names what was needed and the limit, before anything large is allocated.
class ResourceError : public Error {
 public:
  using Error::Error;
};

/// A backend that is not compiled in or has no usable device.
class BackendUnavailable : public Error {
 public:
  using Error::Error;
};

}  // namespace octrace
