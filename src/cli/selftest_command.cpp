#include "selftest_command.hpp"

#include <cstdio>
#include <cstdlib>
#include <iostream>

#include "commands.hpp"
#include "flags.hpp"
#include "io/output_file.hpp"
#include "selftest/selftest.hpp"
#include "vkrot/error.hpp"

namespace vkrot::cli {

void addSelftest(CLI::App& app, SelftestCommand& c) {
  c.app = app.add_subcommand(
      "selftest",
      "Run every kernel and every GLSL library function on a Vulkan device against a double "
      "reference, and the driver builtins the library relies on; one row per function");
  c.app->add_option("--device", c.device,
                    "Vulkan device: an index from 'vkrot devices' or a case-insensitive substring of its "
                    "name (default: $VKROT_DEVICE, else automatic)")
      ->type_name("N|NAME");
  c.app->add_option("--json", c.json,
                    "also write the rows as JSON to FILE ('-': standard output, the table then going to "
                    "standard error)")
      ->type_name("FILE");
  c.app->add_flag("--quick", c.quick, "a few thousand cases per function (seconds on lavapipe) instead of 2^18 to 2^20");
  c.app->add_flag("--all-devices", c.allDevices, "run on each usable device in turn");
  // Testing only: replace a row's bound, so that the failure path can be exercised for real.
  c.app->add_option("--testing-bound", c.testingBounds)->group("")->type_name("NAME=VALUE");
  c.app->footer(
      "Each row: the largest error over fixed seeds plus the test suite's edge cases, in the\n"
      "unit its bound is stated in (eps = FLT_EPSILON; eps|p|: relative to the point's length;\n"
      "rad: radians; ulp: units in the last place; x bound: a fraction of a composite bound),\n"
      "the bound, pass/fail and the throughput (cases per second, submit to fence). acos and\n"
      "atan2 are measured for information only: the library does not call them.\n"
      "docs/glsl-reference.md lists the GLSL functions with their bounds and measured errors.\n\n"
      "Exit codes:\n"
      "  0  every row within its bound\n"
      "  1  a row beyond its bound (each is named on stderr), or the JSON file cannot be written\n"
      "  2  usage error\n"
      "  4  no usable Vulkan device, or a Vulkan call failed\n\n");
}

int runSelftest(const SelftestCommand& c) {
  if (c.allDevices && !c.device.empty()) throw UsageError("selftest: --all-devices and --device exclude each other");
  selftest::Options options;
  options.quick = c.quick;
  for (const std::string& b : c.testingBounds) {
    const auto eq = b.find('=');
    char* end = nullptr;
    const double v = eq == std::string::npos ? 0 : std::strtod(b.c_str() + eq + 1, &end);
    if (eq == std::string::npos || eq == 0 || end == b.c_str() + eq + 1 || *end != '\0') {
      throw UsageError("selftest: --testing-bound '" + b + "': expected NAME=VALUE");
    }
    options.boundOverrides[b.substr(0, eq)] = v;
  }
  std::vector<std::string> devices;
  if (c.allDevices) {
    devices = selftest::usableDevices();
  } else {
    const char* env = std::getenv("VKROT_DEVICE");
    devices.push_back(!c.device.empty() ? c.device : env != nullptr ? env : "");
  }
  std::vector<selftest::Report> reports;
  for (const std::string& d : devices) {
    options.device = d;
    try {
      reports.push_back(selftest::run(options));
    } catch (const Error& e) {
      if (e.kind() != Error::Kind::NoDevice) throw;
      // The self-test is about a Vulkan device: a CPU backend is no way round a missing one.
      std::string message = e.what();
      for (const std::string cpu : {", or use a CPU backend", " or use a CPU backend"}) {
        if (message.ends_with(cpu)) message.resize(message.size() - cpu.size());
      }
      std::fprintf(stderr, "vkrot: selftest: %s\n", message.c_str());
      return kExitDevice;
    }
    // With the JSON on standard output, the table goes to standard error.
    (c.json == "-" ? std::cerr : std::cout) << selftest::formatTable(reports.back()) << std::flush;
  }
  if (!c.json.empty()) {
    io::OutputFile out(c.json);
    const std::string text = selftest::toJson(reports);
    out.write(reinterpret_cast<const std::byte*>(text.data()), text.size());
    out.commit();
  }
  bool passed = true;
  for (const selftest::Report& r : reports) {
    for (const std::string& f : r.failures()) {
      std::fprintf(stderr, "vkrot: selftest: %s: %s\n", r.device.name.c_str(), f.c_str());
      passed = false;
    }
  }
  return passed ? kExitOk : kExitFailure;
}

}  // namespace vkrot::cli
