// The vkrot tool against inputs and environments that once gave a wrong exit code or a silent
// wrong result (issue 7): integer positions, failed writes of any output, PLY header versions
// and old exporters' lines, empty inputs, dangling -o symlinks. Runs the built binary through
// /bin/sh with files in a fresh temporary directory; --backend cpu (no Vulkan needed).
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "support/temp_dir.hpp"

namespace {

using ::testing::HasSubstr;
using ::testing::Not;
namespace fs = std::filesystem;

struct Result {
  int code = -1;
  std::string out;
  std::string err;
};

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

class CliHardening : public vkrot::test::TempDirTest {
 protected:
  // Runs `vkrot args...` in the test's directory with stdin from `stdinFile` (default
  // /dev/null) and stdout into `stdoutTarget` (default a file read back as Result::out).
  Result run(const std::vector<std::string>& args, const std::string& stdinFile = "/dev/null",
             const std::string& stdoutTarget = "") {
    std::string command = "cd " + quote(dir_.string()) + " && " + quote(VKROT_CLI_PATH);
    for (const std::string& a : args) command += " " + quote(a);
    const std::string outFile = (dir_ / ".stdout").string(), errFile = (dir_ / ".stderr").string();
    command += " < " + quote(stdinFile) + " > " +
               quote(stdoutTarget.empty() ? outFile : stdoutTarget) + " 2> " + quote(errFile);
    const int status = std::system(command.c_str());
    Result r;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    if (stdoutTarget.empty()) r.out = contents(outFile);
    r.err = contents(errFile);
    fs::remove(outFile);
    fs::remove(errFile);
    return r;
  }

  std::string file(const char* name, const std::string& text) {
    write(path(name), text);
    return path(name);
  }

  std::vector<std::string> files() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_)) names.push_back(e.path().filename());
    std::sort(names.begin(), names.end());
    return names;
  }
};

std::string asciiPly(const std::string& type, const std::string& rows, std::size_t count) {
  return "ply\nformat ascii 1.0\nelement vertex " + std::to_string(count) + "\nproperty " + type +
         " x\nproperty " + type + " y\nproperty " + type + " z\nend_header\n" + rows;
}

// ---- integer positions

TEST_F(CliHardening, IntegerPositionsAreRejectedUnlessRoundingIsAsked) {
  for (const char* type : {"int", "short", "uchar", "int32", "uint16", "char"}) {
    SCOPED_TRACE(type);
    const std::string in = file("in.ply", asciiPly(type, "1 2 3\n4 5 6\n", 2));
    const Result r = run({"rotate", "--backend", "cpu", "--axis-angle-deg", "0,0,1,30", in,
                          "-o", "out.ply"});
    EXPECT_EQ(r.code, 3) << r.err;
    EXPECT_THAT(r.err, HasSubstr("in.ply: the vertex positions x (" ));
    EXPECT_THAT(r.err, HasSubstr("are integers"));
    EXPECT_THAT(r.err, HasSubstr("--round-integer-positions"));
    EXPECT_EQ(files(), (std::vector<std::string>{"in.ply"}));
  }
}

TEST_F(CliHardening, RoundIntegerPositionsReportsTheLargestRounding) {
  const std::string in = file("in.ply", asciiPly("int", "1 2 3\n10 0 0\n", 2));
  const Result r = run({"rotate", "--backend", "cpu", "--axis-angle-deg", "0,0,1,30", in,
                        "--round-integer-positions"});
  ASSERT_EQ(r.code, 0) << r.err;
  // (1, 2, 3) turned by 30 degrees is (-0.134, 2.232, 3); (10, 0, 0) is (8.660, 5, 0).
  EXPECT_THAT(r.out, HasSubstr("end_header\n0 2 3\n9 5 0\n"));
  const double c = std::cos(std::numbers::pi / 6), s = std::sin(std::numbers::pi / 6);
  const double largest = std::max({std::fabs(c - 2 * s), std::fabs(s + 2 * c - 2),
                                   std::fabs(10 * c - 9), std::fabs(10 * s - 5)});
  EXPECT_THAT(r.err, HasSubstr("integer positions rounded to whole numbers; the largest rounding "
                               "is 0.3"));
  EXPECT_NEAR(largest, 0.3397, 1e-4);  // |10 cos 30 - 9|, at vertex 1
  EXPECT_THAT(r.err, HasSubstr("(vertex 1)"));
}

TEST_F(CliHardening, AnIntegerResultOutOfRangeIsBadDataNamingTheFile) {
  // A uchar x of 2 turned by 180 degrees is -2.
  const std::string in = file("in.ply", asciiPly("uchar", "0 0 1\n2 0 0\n", 2));
  const Result r = run({"rotate", "--backend", "cpu", "--axis-angle-deg", "0,0,1,180", in, "-o",
                        "out.ply", "--round-integer-positions"});
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_THAT(r.err, HasSubstr("in.ply: vertex 1: x = -"));
  EXPECT_THAT(r.err, HasSubstr("after the transform does not fit its type uchar (0 to 255)"));
  EXPECT_EQ(files(), (std::vector<std::string>{"in.ply"}));
}

}  // namespace
