// TUM trajectory files, as evo, ORB-SLAM and KISS-ICP write them: one pose per line,
// "timestamp tx ty tz qx qy qz qw" (seconds, metres, a quaternion with its scalar part LAST),
// fields separated by blanks (or commas); blank lines and lines starting with '#' are skipped.
#pragma once

#include <string>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

#include "vkrot/pose.hpp"

namespace vkrot::cli {

// A trajectory read from a TUM file.
struct TumTrajectory {
  std::string name;                      // the file's name for messages ("<stdin>" for -)
  std::vector<double> times;             // strictly increasing, finite
  std::vector<glm::dquat> rotations;     // as given (non-zero, finite; x, y, z, w storage)
  std::vector<glm::dvec3> translations;  // finite

  // Pose::fromRotation of each line (rotations normalised in double).
  std::vector<Pose> poses() const;
};

// Reads `path` ('-' or empty: standard input). Error(Input) (exit 3) "FILE:LINE:COLUMN: ..." for a
// line without exactly 8 fields, a field that is not a finite number, a zero quaternion, a
// timestamp not after the previous one; "FILE: ..." for fewer than 2 poses. Error(Io) when the
// file cannot be read.
TumTrajectory readTum(const std::string& path);

}  // namespace vkrot::cli
