// The --device choice, written once for every backend that has several devices to offer.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace octrace {

// Which of `labels` (one per device, in the backend's numbering) the --device value `spec` names:
// a decimal index, or else the first label that contains spec, compared case-insensitively.
// An empty spec names none and returns nullopt, so that each backend applies its own default
// (OpenCL prefers a GPU, CUDA takes device 0).
//
// Throws OptionError("--device", ...) when spec names no device; the message names spec and lists
// every label with its index. `backend` ("OpenCL", "CUDA") and `label_kind` (what a label holds,
// e.g. "\"platform / device\"") word that message.
std::optional<std::size_t> choose_device(const std::string& spec,
                                         const std::vector<std::string>& labels,
                                         const std::string& backend, const std::string& label_kind);

}  // namespace octrace
