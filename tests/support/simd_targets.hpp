// The Highway targets the CPU fast path was compiled for that this CPU runs, best first: the
// parameters of the tests that force each target in turn (hwy::SetSupportedTargetsForTest).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <hwy/targets.h>

#include "cpufast/cpufast.hpp"

namespace vkrot::test {

inline std::vector<std::int64_t> runnableTargets() {
  std::vector<std::int64_t> out;
  for (std::int64_t t = hwy::SupportedTargets() & cpufast::compiledTargets(); t != 0; t &= t - 1)
    out.push_back(t & -t);
  return out;
}

// A test name for a target parameter (INSTANTIATE_TEST_SUITE_P's name generator).
inline std::string targetTestName(const ::testing::TestParamInfo<std::int64_t>& info) {
  return hwy::TargetName(info.param);
}

}  // namespace vkrot::test
