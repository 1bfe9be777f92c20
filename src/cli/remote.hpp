// `vkrot rotate --remote ADDR` and `vkrot slerp --remote ADDR`: the same commands run through a
// rotation service (`vkrot serve`) instead of an Engine of this process. rotate streams the file
// through TransformCloud (the server parses and writes it with this tool's own code, so the
// output is the same, byte for byte, as a local run on the server's backend); slerp sends its
// quaternions with the Slerp RPC and writes the results here.
#pragma once

#include <span>
#include <string>

#include <glm/gtc/quaternion.hpp>

#include "commands.hpp"
#include "pointcloud/job.hpp"
#include "vkrot/reference.hpp"

namespace vkrot::cli {

// rotate --remote: `job` as parsed (input, output, format, transform); the flags that have no
// remote form (--check, --inverse, --center centroid, de-skew, --round-integer-positions,
// --format binary_big_endian) are UsageErrors naming the flag. Returns the exit code.
int runRotateRemote(const RotateOptions& options, const pointcloud::JobOptions& job);

// slerp --remote: one arc (q0.size() == 1, `uniform`) or element-wise, into `out`; returns the
// server's description for --stats.
std::string remoteSlerp(const std::string& address, bool uniform, std::span<const glm::quat> q0,
                        std::span<const glm::quat> q1, std::span<const float> t,
                        std::span<glm::quat> out, ref::SlerpPath path);

}  // namespace vkrot::cli
