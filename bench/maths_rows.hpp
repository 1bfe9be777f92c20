// vkrot_bench --maths: the rotation-maths rows beside the conversions: the mean rotation and
// Kabsch (alignVectors) at N elements, and keyframe slerp with 32 keyframes at N query times, on
// CpuFast and every Vulkan device, against scalar Eigen / glm loops and a read stream over the
// same bytes measured in the same run.
#pragma once

#include <string>
#include <vector>

namespace bench {

// Runs the rows (args: --quick, --sizes N with a K/M suffix); returns the exit code.
int runMathsRows(const std::vector<std::string>& args);

}  // namespace bench
