// Every backend's compiler must lay the shared structs out exactly as the host does
// (DESIGN.md section 3): the probe kernel reports sizeof and offsetof of each field.
#include <gtest/gtest.h>

#include "backend_or_skip.h"
#include "octrace/error.h"
#include "octrace/kernel_types.h"
#include "octrace/registry.h"
#include "octrace/struct_layout.h"

namespace octrace {
namespace {

class ProbeStructLayout : public testing::TestWithParam<std::string> {};

TEST_P(ProbeStructLayout, MatchesHost) {
  std::unique_ptr<Backend> b;
  OCT_BACKEND_OR_SKIP(b, GetParam())
  const auto host = host_struct_layout();
  auto dev = b->probe_struct_layout();
  ASSERT_GE(dev.size(), host.size());
  dev.resize(host.size());
  EXPECT_EQ(dev, host);
  EXPECT_EQ(host[0], sizeof(OctLinearNode)) << "OCT_PROBE_STRUCTS must start with OctLinearNode";
}

INSTANTIATE_TEST_SUITE_P(AllBackends, ProbeStructLayout, testing::Values("tbb", "opencl", "cuda"));

}  // namespace
}  // namespace octrace
