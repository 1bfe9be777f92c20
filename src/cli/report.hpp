// What the vkrot tool prints for humans: numbers (counts with separators, sizes in KiB/MiB,
// durations, rates), vectors, and the --stats report of a command, all to stderr.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

#include <glm/vec3.hpp>

namespace vkrot::cli {

// The shortest text that reads back as v ("0.1", "1e+300").
std::string shortest(double v);
// v printed with one printf conversion, e.g. printf1("%.3g", v).
std::string printf1(const char* format, double v);
// 1234567 -> "1,234,567".
std::string count(std::uint64_t n);
// "1 point", "2,000 points".
std::string count(std::uint64_t n, const char* noun);
// "512 bytes", "1.50 KiB", "12.3 MiB", ...
std::string bytes(std::uint64_t n);
// "12 us", "3.4 ms", "1.25 s".
std::string duration(double seconds);
// "110 M points/s" (empty when there is nothing to rate).
std::string rate(double items, double seconds, const char* what);
// ", 123 MiB/s" (empty when there is nothing to rate).
std::string throughput(std::uint64_t n, double seconds);
// "(x, y, z)", each as shortest().
std::string vec3Text(const glm::dvec3& v);
// "(w, x, y, z)", each as shortest().
std::string tuple4Text(double a, double b, double c, double d);

// Wall-clock laps of a command.
class Stopwatch {
 public:
  // Seconds since the last lap (or the start).
  double lap();
  // Seconds since the start.
  double total() const;

 private:
  using Clock = std::chrono::steady_clock;
  Clock::time_point start_ = Clock::now();
  Clock::time_point last_ = start_;
};

// The --stats report: a title line, then one aligned line per step or fact, printed at once.
class Report {
 public:
  explicit Report(std::string title) : text_(std::move(title) + "\n") {}
  // "  label       12.3 ms  detail"
  void step(const char* label, double seconds, const std::string& detail);
  // "  label        detail"
  void info(const char* label, const std::string& detail);
  // Writes the report to stderr.
  void print() const;

 private:
  std::string text_;
};

}  // namespace vkrot::cli
