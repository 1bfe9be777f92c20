// `vkrot rotate --trajectory` (rotate_trajectory.hpp).
#include "rotate_trajectory.hpp"

#include <vector>

#include "flags.hpp"
#include "report.hpp"
#include "text_format.hpp"
#include "tum.hpp"

namespace vkrot::cli {

pointcloud::TrajectorySpec trajectorySpec(const RotateOptions& o, std::string& description) {
  std::vector<std::string> others;
  for (const FlagValue& f : o.rotations) others.push_back(f.flag);
  if (o.translate) others.push_back("--translate");
  if (o.center) others.push_back("--center");
  if (o.inverse) others.push_back("--inverse");
  for (const FlagValue& f : o.deskew) others.push_back(f.flag);
  if (o.timeRange) others.push_back("--time-range");
  if (!o.trajectory) {
    if (o.spline) {
      throw UsageError("--spline interpolates the rotations of a trajectory: it needs --trajectory "
                       "FILE --time-property NAME");
    }
    throw UsageError("--time-unit and --time-base give the point times along a trajectory: they "
                     "need --trajectory FILE");
  }
  if (!others.empty()) {
    std::string given;
    for (std::size_t i = 0; i < others.size(); ++i) {
      given += (i == 0 ? "" : i + 1 == others.size() ? " and " : ", ") + others[i];
    }
    throw UsageError("--trajectory is its own transform (each point gets the trajectory's pose at "
                     "its time): do not combine it with " + given +
                     " (a rotation flag, --translate, --center, --inverse, --start-*/--end-* or "
                     "--time-range)");
  }
  if (!o.timeProperty) {
    throw UsageError("--trajectory needs --time-property NAME: the per-point time (a PLY vertex "
                     "property or a named XYZ column)");
  }
  pointcloud::TrajectorySpec spec;
  spec.timeProperty = *o.timeProperty;
  spec.rotation = o.spline ? KeyframeRotation::Spline : KeyframeRotation::Slerp;
  if (o.timeUnit) {
    const std::string& u = *o.timeUnit;
    if (u == "s") {
      spec.timeUnit = 1.0;
    } else if (u == "ms") {
      spec.timeUnit = 1e-3;
    } else if (u == "us") {
      spec.timeUnit = 1e-6;
    } else if (u == "ns") {
      spec.timeUnit = 1e-9;
    } else {
      throw UsageError("--time-unit: " + quoteToken(u) + " is not a unit; use s, ms, us or ns");
    }
  }
  const TumTrajectory tum = readTum(*o.trajectory);
  spec.name = tum.name;
  spec.times = tum.times;
  spec.poses = tum.poses();
  std::string baseText = "0 s";
  if (o.timeBase) {
    if (*o.timeBase == "first-pose") {
      spec.timeBase = tum.times.front();
      baseText = "the first pose's time, " + shortest(spec.timeBase) + " s";
    } else if (parseDouble(*o.timeBase, spec.timeBase) != NumberStatus::Ok) {
      throw UsageError("--time-base: " + quoteToken(*o.timeBase) +
                       " is neither a finite number of seconds nor 'first-pose'");
    } else {
      baseText = shortest(spec.timeBase) + " s";
    }
  }
  description = std::string(o.spline ? "de-skew along the rotation spline of " : "de-skew along the trajectory ") +
                spec.name + " (" +
                count(spec.times.size(), "pose") + ", [" + shortest(spec.times.front()) + ", " +
                shortest(spec.times.back()) + "] s) at each point's time " + baseText + " + '" +
                spec.timeProperty + "' x " + shortest(spec.timeUnit) + " s";
  return spec;
}

}  // namespace vkrot::cli
