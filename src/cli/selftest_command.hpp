// `vkrot selftest`: can this Vulkan device be trusted with vkrot? (src/selftest does the work.)
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace vkrot::cli {

// The selftest command's parsed flags.
struct SelftestCommand {
  CLI::App* app = nullptr;
  std::string device;        // --device; empty: VKROT_DEVICE, else automatic
  std::string json;          // --json FILE ("-": standard output)
  bool quick = false;        // --quick
  bool allDevices = false;   // --all-devices
  std::vector<std::string> testingBounds;  // hidden --testing-bound NAME=VALUE
};

// Adds the `selftest` subcommand to `app`.
void addSelftest(CLI::App& app, SelftestCommand& command);
// Runs it: prints the table, writes the JSON; exit 0 when every row is within its bound, 1
// naming each failure otherwise.
int runSelftest(const SelftestCommand& command);

}  // namespace vkrot::cli
