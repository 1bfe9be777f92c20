// The vkrot tool run as a child with `args`, its output captured in `dir` (and its shader
// cache there), standard input from `stdinFile` if given, within 60 s.
#pragma once

#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

#include "fault/child_process.hpp"

#ifndef VKROT_CLI_PATH
#error "VKROT_CLI_PATH: the path of the vkrot tool"
#endif

namespace vkrot::test {

inline Outcome runCli(const std::vector<std::string>& args, const std::filesystem::path& dir,
                      const std::filesystem::path& stdinFile = {}) {
  ChildOptions c;
  c.argv = {VKROT_CLI_PATH};
  c.argv.insert(c.argv.end(), args.begin(), args.end());
  c.captureDir = dir;
  c.setEnv["VKROT_CACHE_DIR"] = (dir / "cache").string();
  if (!stdinFile.empty()) c.stdinFile = stdinFile;
  return runChild(c, std::chrono::seconds(60));
}

}  // namespace vkrot::test
