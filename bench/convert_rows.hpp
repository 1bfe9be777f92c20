// vkrot_bench --convert: the conversion rows (quaternion -> matrix, matrix -> quaternion,
// quaternion -> Euler, Euler -> quaternion) on CpuFast and every Vulkan device, against glm's and
// Eigen's scalar loops and the stream bandwidth measured in the same run.
#pragma once

#include <string>
#include <vector>

namespace bench {

// Runs the rows (args: --quick, --sizes N[,N...] with K/M suffixes); returns the exit code.
int runConvertRows(const std::vector<std::string>& args);

}  // namespace bench
