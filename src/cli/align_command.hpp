// `vkrot align A B`: the rigid (or similarity) transform that maps the points of B onto those of
// A, in correspondence by index (Engine::umeyama).
#pragma once

#include <string>

#include <CLI/CLI.hpp>

#include "commands.hpp"

namespace vkrot::cli {

// The align command's parsed flags.
struct AlignCommand {
  CLI::App* app = nullptr;
  CommonOptions common;
  std::string target;  // A
  std::string source;  // B
  std::string apply;   // --apply OUT: B transformed onto A; empty: none
  bool scale = false;  // --scale: a similarity (Umeyama with scaling)
};

// Adds the `align` subcommand to `app`.
void addAlign(CLI::App& app, AlignCommand& command);
// Aligns, prints the 4x4 row-major matrix and the RMS residual; returns the exit code.
int runAlign(const AlignCommand& command);

}  // namespace vkrot::cli
