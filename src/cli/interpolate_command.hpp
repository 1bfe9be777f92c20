// `vkrot interpolate`: keyframe slerp of a TUM trajectory at given times (Engine::slerpKeyframes;
// --spline: Engine::rotationSpline, --squad: Engine::squadKeyframes), printed as TUM lines.
#pragma once

#include <string>

#include <CLI/CLI.hpp>

namespace vkrot::cli {

// The interpolate command's parsed flags.
struct InterpolateCommand {
  CLI::App* app = nullptr;
  std::string keyframes;  // TUM file: timestamp tx ty tz qx qy qz qw per line
  std::string times;      // --times t1,t2,...
  std::string timesFile;  // --times-file F: one time per line
  bool clamp = false;
  bool spline = false;  // --spline: the cubic rotation spline (Engine::rotationSpline)
  bool squad = false;   // --squad: GLM's squad (Engine::squadKeyframes)
  std::string backend = "auto";
};

// Adds the `interpolate` subcommand to `app`; `command` must stay where it is.
void addInterpolate(CLI::App& app, InterpolateCommand& command);
// Runs it; returns the exit code (errors are thrown: vkrot::Error(Input) for bad files, exit 3).
int runInterpolate(const InterpolateCommand& command);

}  // namespace vkrot::cli
