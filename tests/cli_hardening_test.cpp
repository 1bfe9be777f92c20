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

#include "io/point_stream.hpp"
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
    for (const auto& e : fs::directory_iterator(dir_.dir())) names.push_back(e.path().filename());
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

// ---- every output's failed write is exit 1

TEST_F(CliHardening, AFailedWriteOfStandardOutputIsExit1) {
  const std::vector<std::vector<std::string>> commands = {
      {"devices", "--backend", "cpu"},
      {"rotate", "--help"},
      {"--help"},
      {"--version"},
      {"slerp", "--backend", "cpu", "--from-wxyz", "1,0,0,0", "--to-wxyz", "0,0,0,1", "--t", "0.5"},
  };
  for (const auto& args : commands) {
    SCOPED_TRACE(args.front() + " " + args.back());
    const Result ok = run(args);
    EXPECT_EQ(ok.code, 0) << ok.err;
    EXPECT_FALSE(ok.out.empty());
    const Result full = run(args, "/dev/null", "/dev/full");
    EXPECT_EQ(full.code, 1) << full.err;
    EXPECT_THAT(full.err, ::testing::AnyOf(HasSubstr("standard output"), HasSubstr("<stdout>")));
  }
}

// ---- PLY headers

TEST_F(CliHardening, PlyVersionsOtherThan1Point0AreRejected) {
  for (const char* version : {"2.0", "1.1", "0.9", "1"}) {
    SCOPED_TRACE(version);
    const std::string in = file("in.ply", "ply\nformat ascii " + std::string(version) +
                                              "\nelement vertex 1\nproperty float x\nproperty "
                                              "float y\nproperty float z\nend_header\n1 2 3\n");
    const Result r = run({"rotate", "--backend", "cpu", "--quat-wxyz", "1,0,0,0", in});
    EXPECT_EQ(r.code, 3) << r.err;
    EXPECT_THAT(r.err, HasSubstr("in.ply: line 2: PLY version \"" + std::string(version) +
                                 "\" is not supported: only 1.0"));
    EXPECT_EQ(r.out, "");
  }
}

TEST_F(CliHardening, OldBlenderHeaderLineIsKeptAsACommentWithAWarning) {
  const std::string blender = "Created by Blender3D 247 - www.blender.org, source file: 'x.blend'";
  const std::string body =
      "element vertex 2\nproperty float x\nproperty float y\nproperty float z\nend_header\n"
      "1 0 0\n0 1 0\n";
  const std::string in = file("in.ply", "ply\nformat ascii 1.0\n" + blender + "\n" + body);
  const Result r = run({"rotate", "--backend", "cpu", "--axis-angle-deg", "0,0,1,90", in});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("vkrot: warning: " + in + ": line 3: unknown header line"));
  EXPECT_THAT(r.err, HasSubstr("kept as a comment"));
  EXPECT_EQ(r.out.substr(0, r.out.find("element")),
            "ply\nformat ascii 1.0\ncomment " + blender + "\n");
  EXPECT_EQ(vkrot::test::TempDirTest::contents(in).size(), contents(in).size());
  // The same word after the first element, or before the format line, stays an error.
  const std::pair<std::string, std::string> bad[] = {
      {"ply\nformat ascii 1.0\nelement vertex 2\n" + blender + "\n" + body.substr(17),
       "line 4: unknown header keyword \"Created\""},
      {"ply\n" + blender + "\nformat ascii 1.0\n" + body,
       "line 2: unknown header keyword \"Created\" before the format line"}};
  for (const auto& [text, message] : bad) {
    const std::string badIn = file("bad.ply", text);
    const Result e = run({"rotate", "--backend", "cpu", "--axis-angle-deg", "0,0,1,90", badIn});
    EXPECT_EQ(e.code, 3) << e.err;
    EXPECT_THAT(e.err, HasSubstr(message));
  }
}

// ---- empty inputs

TEST_F(CliHardening, AnEmptyFileNamedPlyIsNotAPly) {
  const std::string in = file("in.ply", "");
  const Result r = run({"rotate", "--backend", "cpu", "--quat-wxyz", "1,0,0,0", in, "-o",
                        "out.ply"});
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_THAT(r.err, HasSubstr("in.ply: empty file"));
  EXPECT_EQ(files(), (std::vector<std::string>{"in.ply"}));
}

TEST_F(CliHardening, AnEmptyInputWrittenAsPlyIsAPlyOfZeroVertices) {
  const std::string empty = file("empty", "");
  struct Case {
    std::vector<std::string> args;
    std::string format;
  };
  const Case cases[] = {
      {{empty, "-o", "out.ply"}, "binary_little_endian"},
      {{"-o", "out.ply", "--format", "ascii"}, "ascii"},  // standard input
      {{empty, "-o", "out.ply", "--format", "binary_big_endian"}, "binary_big_endian"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> args = {"rotate", "--backend", "cpu", "--quat-wxyz", "1,0,0,0"};
    args.insert(args.end(), c.args.begin(), c.args.end());
    const Result r = run(args);
    ASSERT_EQ(r.code, 0) << r.err;
    const std::string out = contents(path("out.ply"));
    EXPECT_THAT(out, HasSubstr("format " + c.format + " 1.0\n"));
    vkrot::io::MemorySource source(out);
    auto reader = vkrot::io::openReader(source);
    ASSERT_EQ(reader->format(), vkrot::io::FileFormat::Ply);
    EXPECT_EQ(reader->points().count, std::optional<std::uint64_t>(0));
    vkrot::io::Chunk chunk;
    EXPECT_FALSE(reader->read(chunk, 10));
    fs::remove(path("out.ply"));
  }
  // Empty XYZ on standard input stays an empty stream, to standard output or a file.
  Result r = run({"rotate", "--backend", "cpu", "--quat-wxyz", "1,0,0,0"});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, "");
  r = run({"rotate", "--backend", "cpu", "--quat-wxyz", "1,0,0,0", "-o", "out.xyz"});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(contents(path("out.xyz")), "");
}

// ---- documentation of limits and of -o symlinks

TEST_F(CliHardening, HelpStatesTheLineAndHeaderLimits) {
  const Result r = run({"rotate", "--help"});
  ASSERT_EQ(r.code, 0);
  EXPECT_THAT(r.out, HasSubstr("an XYZ line, and a PLY header, may be at most 16 MiB long"));
  EXPECT_THAT(r.out, HasSubstr("a dangling link is itself replaced by the output file"));
}

TEST_F(CliHardening, OutputThroughASymlink) {
  const std::string in = file("in.xyz", "1 0 0\n");
  const std::vector<std::string> rotate = {"rotate", "--backend", "cpu", "--quat-wxyz",
                                           "0,0,0,1", in, "-o", "link.xyz"};
  // A dangling link is replaced by the output; its missing target is not created.
  fs::create_symlink("gone.xyz", path("link.xyz"));
  Result r = run(rotate);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_FALSE(fs::is_symlink(path("link.xyz")));
  EXPECT_EQ(contents(path("link.xyz")), "-1 0 0\n");
  EXPECT_FALSE(fs::exists(path("gone.xyz")));
  // A link to a file: the file is replaced, the link stays.
  fs::remove(path("link.xyz"));
  write(path("real.xyz"), "old\n");
  fs::create_symlink("real.xyz", path("link.xyz"));
  r = run(rotate);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::is_symlink(path("link.xyz")));
  EXPECT_EQ(contents(path("real.xyz")), "-1 0 0\n");
}

}  // namespace

// ---- huge and tiny axes and quaternions (the flags are normalised by their largest component)

// The three coordinates of the first data row of `xyz` text.
std::vector<double> firstRow(const std::string& xyz) {
  std::istringstream in(xyz);
  std::vector<double> v(3);
  in >> v[0] >> v[1] >> v[2];
  return v;
}

TEST_F(CliHardening, AxisOfAnyLengthRotatesByTheGivenAngle) {
  const std::string in = file("in.xyz", "1 2 3\n");
  // 30 degrees about x, exactly: (1, 2 cos - 3 sin, 2 sin + 3 cos).
  const long double c = std::cos(std::numbers::pi_v<long double> / 6);
  const long double s = std::sin(std::numbers::pi_v<long double> / 6);
  const double want[3] = {1.0, double(2 * c - 3 * s), double(2 * s + 3 * c)};
  for (const char* backend : {"cpu", "cpu-fast"}) {
    for (const char* axis : {"1", "1e200", "1e-200", "1e300", "1e-300", "4e-320", "1e154", "1e-160"}) {
      SCOPED_TRACE(std::string(backend) + " axis " + axis);
      const Result r = run({"rotate", "--backend", backend, "--check", "--axis-angle-deg",
                            std::string(axis) + ",0,0,30", in});
      ASSERT_EQ(r.code, 0) << r.err;
      const std::vector<double> got = firstRow(r.out);
      // The documented bound, 8 eps |p|, plus the 8-digit text output (4e-8 relative).
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(got[k], want[k], 8 * FLT_EPSILON * 3.75 + 1e-7) << k;
    }
  }
}

TEST_F(CliHardening, QuaternionOfAnyNormIsItsRotation) {
  const std::string in = file("in.xyz", "1 2 3\n");
  struct Case {
    const char* wxyz;
    double want[3];
  };
  const Case cases[] = {{"4e-320,0,0,0", {1, 2, 3}},         // the identity, however small
                        {"0,0,0,4e-320", {-1, -2, 3}},       // a half turn about z
                        {"1e300,0,0,1e300", {-2, 1, 3}},     // a quarter turn about z
                        {"1e-300,0,0,1e-300", {-2, 1, 3}}};
  for (const Case& k : cases) {
    SCOPED_TRACE(k.wxyz);
    const Result r = run({"rotate", "--backend", "cpu", "--check", "--quat-wxyz", k.wxyz, in});
    ASSERT_EQ(r.code, 0) << r.err;
    const std::vector<double> got = firstRow(r.out);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(got[i], k.want[i], 1e-6) << i;
  }
  // A zero or non-finite quaternion is a usage error in the flag's own words.
  for (const char* bad : {"0,0,0,0", "1e309,0,0,0", "nan,0,0,1"}) {
    SCOPED_TRACE(bad);
    const Result r = run({"rotate", "--backend", "cpu", "--quat-wxyz", bad, in});
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_THAT(r.err, HasSubstr("--quat-wxyz"));
    EXPECT_THAT(r.err, Not(HasSubstr("Pose::")));
    EXPECT_EQ(r.out, "");
  }
}
