// Runs the vkrot tool as a program, the way the CLI tests do: the binary is VKROT_CLI_PATH (which
// each CLI test's CMake target defines), run by the shell in a given directory, its exit status,
// standard output and standard error collected.
#pragma once

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "support/temp_dir.hpp"

namespace vkrot::test {

// What one run of the tool gave back.
struct CliResult {
  int code = -1;  // its exit status; -1 when it did not exit (a signal)
  std::string out, err;
};

// Runs `vkrot ARGS` in directory `dir` (ARGS is shell text: the caller quotes paths that need
// it), with standard input from the file `stdinPath` and standard output and error through
// files in `dir` (removed again).
inline CliResult runCli(const std::filesystem::path& dir, const std::string& args,
                        const std::string& stdinPath = "/dev/null") {
  const std::string out = (dir / ".stdout").string(), err = (dir / ".stderr").string();
  const std::string cmd = "cd '" + dir.string() + "' && '" + std::string(VKROT_CLI_PATH) + "' " + args + " <'" +
                          stdinPath + "' >'" + out + "' 2>'" + err + "'";
  const int status = std::system(cmd.c_str());
  CliResult r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = readFile(out);
  r.err = readFile(err);
  std::filesystem::remove(out);
  std::filesystem::remove(err);
  return r;
}

// As runCli, with the text `input` on standard input (written to a file in `dir` first).
inline CliResult runCliWithInput(const std::filesystem::path& dir, const std::string& args, const std::string& input) {
  const std::filesystem::path in = dir / ".stdin";
  writeFile(in, input);
  CliResult r = runCli(dir, args, in.string());
  std::filesystem::remove(in);
  return r;
}

}  // namespace vkrot::test
