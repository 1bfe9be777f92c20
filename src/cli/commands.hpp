// The vkrot tool's commands, after the command line has been parsed. Each returns its exit code
// or throws: UsageError (flags), vkrot::Error (input, I/O, device), CheckFailed (--check).
#pragma once

#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "pointcloud/job.hpp"

namespace vkrot::cli {

enum ExitCode : int {
  kExitOk = 0,
  kExitFailure = 1,  // anything else: I/O errors, --check beyond the documented bound
  kExitUsage = 2,    // bad flags or flag values
  kExitInput = 3,    // malformed input data
  kExitDevice = 4,   // no usable Vulkan device, or a Vulkan call failed
};

// --check found a result beyond its documented bound: one type for rotate (thrown by the
// point-cloud job) and slerp. Exit code 1.
using CheckFailed = pointcloud::CheckFailed;

// A flag as given on the command line: its name (e.g. "--quat-wxyz") and its value.
struct FlagValue {
  std::string flag;
  std::string value;
};

struct CommonOptions {
  std::string device;              // --device; empty: VKROT_DEVICE, else automatic
  std::string backend = "auto";  // --backend: "vulkan", "cpu", "cpu-fast" or "auto"
};

struct DevicesOptions {
  CommonOptions common;
};

struct RotateOptions {
  CommonOptions common;
  std::string input;                 // empty or "-": standard input
  std::string output;                // empty or "-": standard output
  std::vector<FlagValue> rotations;  // the rotation flags given; exactly one is valid
  std::optional<std::string> translate;  // --translate tx,ty,tz
  std::optional<std::string> center;     // --center cx,cy,cz | centroid
  bool inverse = false;
  std::vector<FlagValue> deskew;  // --start-quat-wxyz, --start-translate, --end-...
  std::optional<std::string> timeProperty;
  std::optional<std::string> timeRange;
  std::optional<std::string> trajectory;  // --trajectory FILE (TUM): de-skew along its poses
  std::optional<std::string> timeUnit;    // --time-unit s|ms|us|ns
  std::optional<std::string> timeBase;    // --time-base SECONDS|first-pose
  bool spline = false;                    // --spline: the trajectory's rotation spline, not slerp
  std::optional<std::string> format;  // --format
  std::size_t chunkPoints = 0;        // --chunk-points (hidden); 0: the library's default
  bool progress = false;              // --progress (else only when stderr is a terminal)
  bool check = false;
  bool stats = false;
  bool roundIntegerPositions = false;  // --round-integer-positions
  std::optional<std::string> remote;   // --remote ADDR: run through a service (remote.hpp)
};

struct SlerpOptions {
  CommonOptions common;
  std::string input;
  std::string output;
  std::vector<FlagValue> from;  // --from-wxyz / --from-xyzw given
  std::vector<FlagValue> to;    // --to-wxyz / --to-xyzw given
  std::optional<std::string> t;
  bool direct = false;  // SlerpPath::Direct
  bool xyzw = false;    // input rows and output in x y z w order
  bool check = false;
  bool stats = false;
  std::optional<std::string> remote;  // --remote ADDR
};

int runDevices(const DevicesOptions& options);
int runRotate(const RotateOptions& options);
int runSlerp(const SlerpOptions& options);

}  // namespace vkrot::cli
