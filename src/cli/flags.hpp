// Values of the vkrot tool's flags: comma-separated number lists, quaternions, axis-angles.
// Every error throws UsageError with a message that starts with the flag's name.
#pragma once

#include <array>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace vkrot {
enum class Backend;  // vkrot/engine.hpp
}

namespace vkrot::cli {

// A bad command line: an unknown flag, a missing or malformed flag value. Exit code 2.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// --backend's value, any case: vulkan, cpu, cpu-fast or auto.
Backend parseBackend(const std::string& value);

// Exactly `count` comma-separated numbers (blanks around each allowed), parsed as double;
// `names` spells them for messages, e.g. "w,x,y,z".
std::vector<double> parseDoubleList(std::string_view flag, std::string_view value,
                                    std::size_t count, std::string_view names);

// One or more comma-separated float32 numbers (e.g. slerp's --t list).
std::vector<float> parseFloatList(std::string_view flag, std::string_view value);

// Component order of a quaternion flag.
enum class QuatOrder { Wxyz, Xyzw };
// A quaternion given on the command line, returned scalar first: (w, x, y, z). Rejects a zero
// quaternion (not a rotation); need not be unit length.
std::array<double, 4> parseQuaternion(std::string_view flag, std::string_view value,
                                      QuatOrder order);

enum class AngleUnit { Degrees, Radians };
struct AxisAngleValue {
  std::array<double, 3> axis;  // as given, any non-zero length (zero only with a zero angle)
  double angle;                // as given, in `unit`
  double radians;              // the angle in radians; degrees are reduced modulo 360 first
};
// "ax,ay,az,angle". Rejects a zero axis with a non-zero angle.
AxisAngleValue parseAxisAngle(std::string_view flag, std::string_view value, AngleUnit unit);

}  // namespace vkrot::cli
