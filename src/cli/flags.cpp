#include "flags.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <numbers>

#include "text_format.hpp"
#include "vkrot/engine.hpp"

namespace vkrot::cli {
namespace {

std::string_view trimBlanks(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

// The comma-separated elements of a flag value, blanks trimmed; none may be empty.
std::vector<std::string_view> splitList(std::string_view flag, std::string_view value,
                                        std::string_view expected) {
  if (trimBlanks(value).empty()) {
    throw UsageError(std::string(flag) + ": empty value; expected " + std::string(expected));
  }
  std::vector<std::string_view> items;
  for (std::size_t start = 0;;) {
    const std::size_t comma = value.find(',', start);
    const std::string_view item =
        trimBlanks(value.substr(start, comma == std::string_view::npos ? comma : comma - start));
    if (item.empty()) {
      throw UsageError(std::string(flag) + ": empty element " + std::to_string(items.size() + 1) +
                       " in " + quoteToken(value) + "; expected " + std::string(expected));
    }
    items.push_back(item);
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return items;
}

[[noreturn]] void badNumber(std::string_view flag, std::string_view item, NumberStatus status,
                            std::string_view type) {
  std::string what = std::string(flag) + ": " + quoteToken(item);
  switch (status) {
    case NumberStatus::OutOfRange: what += " is out of " + std::string(type) + " range"; break;
    case NumberStatus::NotFinite: what += " is not a finite number"; break;
    default: what += " is not a number"; break;
  }
  throw UsageError(what);
}

}  // namespace

std::vector<double> parseDoubleList(std::string_view flag, std::string_view value,
                                    std::size_t count, std::string_view names) {
  const std::string expected =
      std::to_string(count) + " comma-separated numbers " + std::string(names);
  const auto items = splitList(flag, value, expected);
  if (items.size() != count) {
    throw UsageError(std::string(flag) + ": expected " + expected + ", found " +
                     std::to_string(items.size()) + " in " + quoteToken(value));
  }
  std::vector<double> out(count);
  for (std::size_t i = 0; i < count; ++i) {
    const NumberStatus status = parseDouble(items[i], out[i]);
    if (status != NumberStatus::Ok) badNumber(flag, items[i], status, "double");
  }
  return out;
}

std::vector<float> parseFloatList(std::string_view flag, std::string_view value) {
  const auto items = splitList(flag, value, "comma-separated numbers, e.g. 0,0.5,1");
  std::vector<float> out(items.size());
  for (std::size_t i = 0; i < items.size(); ++i) {
    const NumberStatus status = parseFloat(items[i], out[i]);
    if (status != NumberStatus::Ok) badNumber(flag, items[i], status, "float");
  }
  return out;
}

std::array<double, 4> parseQuaternion(std::string_view flag, std::string_view value,
                                      QuatOrder order) {
  const bool wxyz = order == QuatOrder::Wxyz;
  const auto v = parseDoubleList(flag, value, 4, wxyz ? "w,x,y,z" : "x,y,z,w");
  const std::array<double, 4> q =
      wxyz ? std::array{v[0], v[1], v[2], v[3]} : std::array{v[3], v[0], v[1], v[2]};
  if (q[0] == 0 && q[1] == 0 && q[2] == 0 && q[3] == 0) {
    throw UsageError(std::string(flag) + ": the zero quaternion is not a rotation");
  }
  return q;
}

AxisAngleValue parseAxisAngle(std::string_view flag, std::string_view value, AngleUnit unit) {
  const bool degrees = unit == AngleUnit::Degrees;
  const auto v = parseDoubleList(flag, value, 4, degrees ? "ax,ay,az,degrees" : "ax,ay,az,radians");
  AxisAngleValue out{{v[0], v[1], v[2]}, v[3], 0.0};
  if (v[0] == 0 && v[1] == 0 && v[2] == 0 && v[3] != 0) {
    throw UsageError(std::string(flag) + ": a zero axis with a non-zero angle is not a rotation");
  }
  // Reducing degrees first is exact, and keeps large angles (720.5) accurate in radians.
  out.radians = degrees ? std::fmod(v[3], 360.0) * (std::numbers::pi / 180.0) : v[3];
  return out;
}

Backend parseBackend(const std::string& value) {
  std::string name = value;
  std::transform(name.begin(), name.end(), name.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (name == "vulkan") return Backend::Vulkan;
  if (name == "cpu") return Backend::Cpu;
  if (name == "cpu-fast") return Backend::CpuFast;
  if (name == "auto") return Backend::Auto;
  throw UsageError("--backend: " + quoteToken(value) + " is not a backend; use vulkan, cpu, cpu-fast or auto");
}

}  // namespace vkrot::cli
