#include "report.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>

namespace vkrot::cli {

std::string shortest(double v) {
  char buf[32];
  return std::string(buf, std::to_chars(buf, buf + sizeof buf, v).ptr);
}

std::string printf1(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

std::string count(std::uint64_t n) {
  const std::string digits = std::to_string(n);
  std::string out;
  for (std::size_t i = 0; i < digits.size(); ++i) {
    if (i > 0 && (digits.size() - i) % 3 == 0) out += ',';
    out += digits[i];
  }
  return out;
}

std::string count(std::uint64_t n, const char* noun) {
  return count(n) + " " + noun + (n == 1 ? "" : "s");
}

std::string bytes(std::uint64_t n) {
  if (n < 1024) return std::to_string(n) + " bytes";
  static constexpr const char* kUnits[] = {"KiB", "MiB", "GiB", "TiB"};
  double v = static_cast<double>(n) / 1024;
  int unit = 0;
  while (v >= 1024 && unit < 3) {
    v /= 1024;
    ++unit;
  }
  const char* format = v == std::floor(v) ? "%.0f " : v < 10 ? "%.2f " : "%.1f ";
  return printf1(format, v) + kUnits[unit];
}

std::string duration(double seconds) {
  if (seconds < 1e-3) return printf1("%.0f us", seconds * 1e6);
  if (seconds < 1) return printf1("%.1f ms", seconds * 1e3);
  return printf1("%.2f s", seconds);
}

std::string rate(double items, double seconds, const char* what) {
  if (seconds <= 0 || items <= 0) return {};
  const double r = items / seconds;
  if (r >= 1e9) return printf1("%.2f G", r / 1e9) + what + "/s";
  if (r >= 1e6) return printf1("%.1f M", r / 1e6) + what + "/s";
  if (r >= 1e3) return printf1("%.1f k", r / 1e3) + what + "/s";
  return printf1("%.0f ", r) + what + "/s";
}

std::string throughput(std::uint64_t n, double seconds) {
  if (seconds <= 0 || n == 0) return {};
  return ", " + bytes(static_cast<std::uint64_t>(static_cast<double>(n) / seconds)) + "/s";
}

namespace {

// "(a, b, c, ...)". (Appended piece by piece: GCC 12's -Wrestrict misfires at -O3 on
// "literal" + std::string, GCC bug 105329.)
template <class... T>
std::string tupleText(const T&... values) {
  std::string text = "(";
  const char* separator = "";
  ((text += separator, text += shortest(values), separator = ", "), ...);
  text += ')';
  return text;
}

}  // namespace

std::string vec3Text(const glm::dvec3& v) { return tupleText(v.x, v.y, v.z); }
std::string tuple4Text(double a, double b, double c, double d) { return tupleText(a, b, c, d); }

double Stopwatch::lap() {
  const auto now = Clock::now();
  const double s = std::chrono::duration<double>(now - last_).count();
  last_ = now;
  return s;
}

double Stopwatch::total() const {
  return std::chrono::duration<double>(Clock::now() - start_).count();
}

void Report::step(const char* label, double seconds, const std::string& detail) {
  char head[64];
  std::snprintf(head, sizeof head, "  %-12s %10s", label, duration(seconds).c_str());
  text_ += head;
  if (!detail.empty()) text_ += "  " + detail;
  text_ += '\n';
}

void Report::info(const char* label, const std::string& detail) {
  char head[32];
  std::snprintf(head, sizeof head, "  %-12s ", label);
  text_ += head + detail + '\n';
}

void Report::print() const { std::fputs(text_.c_str(), stderr); }

}  // namespace vkrot::cli
