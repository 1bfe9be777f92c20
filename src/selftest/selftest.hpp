// vkrot's device self-test (`vkrot selftest`): can this Vulkan device be trusted with vkrot?
// Runs every Engine kernel through the public API and every GLSL library function (and the
// driver builtins they rely on) through selftest_glsl.comp, on fixed seeds plus the test suite's
// edge cases, and compares each result with a double-precision reference. Above engine and gpu
// in the layering; no Vulkan type in this header.
#pragma once

#include <cstddef>
#include <map>
#include <string>
#include <vector>

#include "vkrot/device.hpp"

namespace vkrot::selftest {

struct Options {
  std::string device;  // selector as EngineOptions::device ("1", "llvmpipe"); empty: automatic
  bool quick = false;  // a few thousand cases per function (seconds on lavapipe); else ~1 M
  // Testing: replaces the bound of the named rows (so that the failure path can be exercised).
  std::map<std::string, double> boundOverrides;
};

// One row of the report: a kernel, a GLSL function or a builtin.
struct Row {
  std::string group;  // "kernel", "glsl" or "builtin"
  std::string name;   // "rotate_quat", "quat_slerp", "sin"
  std::string unit;   // what error and bound count: "eps|p|", "rad", "eps", "ulp", "mismatches"
  double maxError = 0;
  double bound = 0;
  bool informational = false;  // measured, never a failure (acos, atan2)
  // A second measure where the bound has two parts (slerp: | |q| - 1 | in eps).
  std::string unit2;
  double maxError2 = 0;
  double bound2 = 0;
  std::size_t cases = 0;
  double seconds = 0;  // device time of the cases (wall clock around submit and wait)
  bool nonFinite = false;  // a finite input gave a non-finite result

  bool passed() const;
  double throughput() const { return seconds > 0 ? static_cast<double>(cases) / seconds : 0; }
};

// The rows of one device.
struct Report {
  DeviceInfo device;
  bool quick = false;
  std::vector<Row> rows;

  bool passed() const;
  std::vector<std::string> failures() const;  // "quat_slerp: 5.1e-07 rad > bound 4e-07"
};

// Runs the self-test on the device options.device selects. Throws vkrot::Error (NoDevice, ...).
Report run(const Options& options);

// Every usable device's index, for --all-devices.
std::vector<std::string> usableDevices();

// The table `vkrot selftest` prints.
std::string formatTable(const Report& report);
// JSON of several devices' reports: {"vkrot_selftest": 1, "devices": [{...}, ...]}.
std::string toJson(const std::vector<Report>& reports);

}  // namespace vkrot::selftest
