// `vkrot mean`: the weighted mean rotation of the quaternions on standard input.
#pragma once

#include <string>

#include <CLI/CLI.hpp>

#include "commands.hpp"

namespace vkrot::cli {

// The mean command's parsed flags.
struct MeanCommand {
  CLI::App* app = nullptr;
  CommonOptions common;
  std::string input;          // empty or "-": standard input
  std::string order = "wxyz";  // the quaternions' component order in and out
};

// Adds the `mean` subcommand to `app`.
void addMean(CLI::App& app, MeanCommand& command);
// Reads, averages, prints "w x y z" (or x y z w); returns the exit code.
int runMean(const MeanCommand& command);

}  // namespace vkrot::cli
