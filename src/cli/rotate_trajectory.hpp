// `vkrot rotate --trajectory`: the de-skew along a TUM trajectory from the rotate command's flags.
#pragma once

#include <string>

#include "commands.hpp"
#include "pointcloud/job.hpp"

namespace vkrot::cli {

// The TrajectorySpec of --trajectory FILE (read here: tum.hpp), --time-property, --time-unit
// s|ms|us|ns, --time-base SECONDS|first-pose and --spline (the rotation spline through the
// poses instead of slerp); `description` gets the --stats line. UsageError for --time-unit,
// --time-base or --spline without --trajectory, for any flag of another transform given
// with it (naming them), a missing --time-property, an unknown unit or a bad base;
// Error(Input) for a bad TUM file.
pointcloud::TrajectorySpec trajectorySpec(const RotateOptions& options, std::string& description);

}  // namespace vkrot::cli
