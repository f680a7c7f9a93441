// The --device choice every multi-device backend shares (backends/common/device_choice.h). Needs
// no device: the labels are made up.
#include <gtest/gtest.h>

#include "common/device_choice.h"
#include "octrace/error.h"

namespace octrace {
namespace {

const std::vector<std::string> kLabels = {"Portable Computing Language / pthread-cpu",
                                          "NVIDIA CUDA / NVIDIA H100", "NVIDIA CUDA / NVIDIA A100"};

std::string message_of(const std::string& spec, const std::vector<std::string>& labels) {
  try {
    choose_device(spec, labels, "Test", "\"platform / device\"");
  } catch (const OptionError& e) {
    return e.what();
  }
  ADD_FAILURE() << "--device " << spec << " was accepted";
  return {};
}

TEST(DeviceChoice, EmptyLeavesTheDefaultToTheBackend) {
  EXPECT_EQ(choose_device("", kLabels, "Test", "x"), std::nullopt);
  EXPECT_EQ(choose_device("", {}, "Test", "x"), std::nullopt);
}

TEST(DeviceChoice, IndexOrFirstCaseInsensitiveSubstring) {
  EXPECT_EQ(choose_device("0", kLabels, "Test", "x"), 0u);
  EXPECT_EQ(choose_device("2", kLabels, "Test", "x"), 2u);
  EXPECT_EQ(choose_device("002", kLabels, "Test", "x"), 2u);
  EXPECT_EQ(choose_device("h100", kLabels, "Test", "x"), 1u);
  EXPECT_EQ(choose_device("nvidia", kLabels, "Test", "x"), 1u) << "the first match wins";
  EXPECT_EQ(choose_device("PTHREAD", kLabels, "Test", "x"), 0u);
  // "1x" is not all digits, so it is a substring, and no label contains it.
  EXPECT_NE(message_of("1x", kLabels).find("no Test device matches '1x'"), std::string::npos);
}

TEST(DeviceChoice, RefusalNamesTheValueAndListsTheDevices) {
  for (const char* spec : {"3", "99999999999999999999999", "no-such-device"}) {
    const std::string msg = message_of(spec, kLabels);
    EXPECT_EQ(msg.rfind("--device: ", 0), 0u) << msg;
    EXPECT_NE(msg.find(spec), std::string::npos) << msg;
    EXPECT_NE(msg.find("\n  0: Portable Computing Language / pthread-cpu"), std::string::npos)
        << msg;
    EXPECT_NE(msg.find("\n  2: NVIDIA CUDA / NVIDIA A100"), std::string::npos) << msg;
  }
  EXPECT_NE(message_of("no-such-device", kLabels).find("substring of \"platform / device\""),
            std::string::npos);
  EXPECT_NE(message_of("0", {}).find("the devices are: none"), std::string::npos);
}

}  // namespace
}  // namespace octrace
