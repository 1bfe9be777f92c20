// `vkrot convert`: rotations on standard input (one per line) written in another format on
// standard output, through the Engine's batched conversion kernels.
#pragma once

#include <string>

#include <CLI/CLI.hpp>

#include "commands.hpp"

namespace vkrot::cli {

// The convert command's parsed flags.
struct ConvertCommand {
  CLI::App* app = nullptr;
  CommonOptions common;
  std::string from;
  std::string to;
  std::string input = "-";
  std::string output = "-";
  bool gimbalFlag = false;  // --gimbal-flag: a 4th column 0/1 after Euler angles
};

// Adds the `convert` subcommand to `app` (the caller adds the common --device/--backend flags).
void addConvert(CLI::App& app, ConvertCommand& command);
// Runs it; returns the exit code (errors throw as the other commands' do).
int runConvert(const ConvertCommand& command);

}  // namespace vkrot::cli
