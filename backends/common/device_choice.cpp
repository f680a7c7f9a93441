#include "common/device_choice.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cstdint>

#include "octrace/error.h"

namespace octrace {

namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

std::string device_list(const std::vector<std::string>& labels) {
  if (labels.empty()) return " none";
  std::string s;
  for (std::size_t i = 0; i < labels.size(); ++i) s += fmt::format("\n  {}: {}", i, labels[i]);
  return s;
}

bool all_digits(const std::string& s) {
  return std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c) != 0; });
}

}  // namespace

std::optional<std::size_t> choose_device(const std::string& spec,
                                         const std::vector<std::string>& labels,
                                         const std::string& backend,
                                         const std::string& label_kind) {
  if (spec.empty()) return std::nullopt;
  if (all_digits(spec)) {
    // An index too large for 64 bits is out of range like any other.
    std::uint64_t index = 0;
    const auto [end, ec] = std::from_chars(spec.data(), spec.data() + spec.size(), index);
    if (ec == std::errc() && end == spec.data() + spec.size() && index < labels.size()) {
      return static_cast<std::size_t>(index);
    }
    throw OptionError("--device", fmt::format("{} device index {} is out of range; the devices "
                                              "are:{}",
                                              backend, spec, device_list(labels)));
  }
  const std::string needle = lower(spec);
  for (std::size_t i = 0; i < labels.size(); ++i) {
    if (lower(labels[i]).find(needle) != std::string::npos) return i;
  }
  throw OptionError("--device", fmt::format("no {} device matches '{}' (an index or a substring of "
                                            "{}); the devices are:{}",
                                            backend, spec, label_kind, device_list(labels)));
}

}  // namespace octrace
