// `vkrot serve`: the rotation service's flags (src/service/serve_options.hpp) and its run.
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "serve_options.hpp"

namespace vkrot::cli {

// The serve command's parsed flags.
struct ServeCommand {
  CLI::App* app = nullptr;
  service::ServeOptions options;
  std::string backend = "auto";
  std::string drainTimeout = "10s";
  unsigned testDelayMs = 0;
};

// Adds the `serve` subcommand to `app`.
void addServe(CLI::App& app, ServeCommand& command);
// Runs the server; returns the exit code.
int runServe(ServeCommand& command);

}  // namespace vkrot::cli
