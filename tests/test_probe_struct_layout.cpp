// Every backend's compiler must lay the shared structs out exactly as the host does
// (DESIGN.md section 3): the probe kernel reports sizeof and offsetof of each field.
#include <gtest/gtest.h>

#include "octrace/error.h"
#include "octrace/kernel_types.h"
#include "octrace/registry.h"
// clang-format off
#include "kernel/kernel_globals.h"
#include "kernel/probe.h"
// clang-format on

namespace octrace {
namespace {

std::vector<std::uint32_t> host_layout() {
  std::vector<std::uint32_t> v;
#define OCT_X_HOST_SIZE(T) v.push_back(static_cast<std::uint32_t>(sizeof(T)));
  OCT_PROBE_STRUCTS(OCT_X_HOST_SIZE)
#undef OCT_X_HOST_SIZE
#define OCT_X_HOST_OFFSET(T, f) v.push_back(static_cast<std::uint32_t>(offsetof(T, f)));
  OCT_PROBE_FIELDS(OCT_X_HOST_OFFSET)
#undef OCT_X_HOST_OFFSET
  return v;
}

class ProbeStructLayout : public testing::TestWithParam<std::string> {};

TEST_P(ProbeStructLayout, MatchesHost) {
  std::unique_ptr<Backend> b;
  try {
    b = create_backend(GetParam());
  } catch (const BackendUnavailable& e) {
    GTEST_SKIP() << "backend " << GetParam() << " unavailable: " << e.what();
  }
  const auto host = host_layout();
  auto dev = b->probe_struct_layout();
  ASSERT_GE(dev.size(), host.size());
  dev.resize(host.size());
  EXPECT_EQ(dev, host);
  EXPECT_EQ(host[0], sizeof(OctNode)) << "OCT_PROBE_STRUCTS must start with OctNode";
}

INSTANTIATE_TEST_SUITE_P(AllBackends, ProbeStructLayout, testing::Values("tbb", "opencl", "cuda"));

}  // namespace
}  // namespace octrace
