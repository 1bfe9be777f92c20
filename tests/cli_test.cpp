// The vkrot tool run as a program (fork/exec of the built binary, files in a fresh temporary
// directory). Results are checked against the double-precision reference computed here, on the
// float inputs this test wrote, with the engine's documented bounds.
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cfloat>
#include <charconv>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <numbers>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "io/point_stream.hpp"
#include "support/double_reference.hpp"
#include "support/io_helpers.hpp"
#include "support/ply_files.hpp"
#include "support/ply_shapes.hpp"
#include "support/temp_dir.hpp"
#include "vkrot/engine.hpp"
#include "vkrot/reference.hpp"

extern char** environ;

namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::StartsWith;
namespace fs = std::filesystem;
using vkrot::ref::SlerpPath;
using vkrot::test::readFile;
using vkrot::test::TempDir;
using vkrot::test::writeFile;

constexpr double kRotateTolerance = 8 * FLT_EPSILON;  // times |p|
constexpr double kSlerpAngleTolerance = 4e-7;         // radians
constexpr double kSlerpNormTolerance = 4 * FLT_EPSILON;

struct Result {
  int code = -1;
  std::string out;
  std::string err;
};

struct RunOptions {
  std::optional<std::string> stdinText;  // else /dev/null
  bool stdinNeverEnds = false;           // stdin a pipe kept open: reading it would hang
  std::map<std::string, std::string> env;
  // RLIMIT_FSIZE for the tool (SIGXFSZ ignored, so a write past it fails with EFBIG).
  std::optional<rlim_t> fileSizeLimit;
};

// Runs the vkrot binary with `args` in directory `cwd`; stdout and stderr are captured in
// `captureDir`. Fails the test if it runs longer than 20 s (then kills it).
Result runVkrot(const std::vector<std::string>& args, const fs::path& cwd,
                const fs::path& captureDir, const RunOptions& options) {
  const std::string outPath = (captureDir / "stdout").string();
  const std::string errPath = (captureDir / "stderr").string();
  const std::string inPath = (captureDir / "stdin").string();
  if (options.stdinText) writeFile(inPath, *options.stdinText);

  // Everything the child needs is prepared here: after fork it only opens files and execs.
  std::vector<std::string> envStrings;
  for (char** e = environ; *e; ++e) {
    const std::string entry = *e;
    if (!options.env.count(entry.substr(0, entry.find('=')))) envStrings.push_back(entry);
  }
  for (const auto& [name, value] : options.env) envStrings.push_back(name + "=" + value);
  std::vector<char*> envp;
  for (std::string& e : envStrings) envp.push_back(e.data());
  envp.push_back(nullptr);
  std::vector<std::string> argStrings = {VKROT_CLI_PATH};
  argStrings.insert(argStrings.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argStrings) argv.push_back(a.data());
  argv.push_back(nullptr);
  const std::string stdinSource = options.stdinText ? inPath : "/dev/null";
  int pipeFds[2] = {-1, -1};
  if (options.stdinNeverEnds && ::pipe(pipeFds) != 0) throw std::runtime_error("pipe failed");

  const pid_t pid = ::fork();
  if (pid == 0) {
    const int in = options.stdinNeverEnds ? pipeFds[0] : ::open(stdinSource.c_str(), O_RDONLY);
    const int out = ::open(outPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int err = ::open(errPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (in < 0 || out < 0 || err < 0 || ::chdir(cwd.c_str()) != 0) ::_exit(126);
    if (options.fileSizeLimit) {
      const struct rlimit limit {*options.fileSizeLimit, *options.fileSizeLimit};
      if (::setrlimit(RLIMIT_FSIZE, &limit) != 0) ::_exit(126);
      ::signal(SIGXFSZ, SIG_IGN);
    }
    ::dup2(in, 0);
    ::dup2(out, 1);
    ::dup2(err, 2);
    if (options.stdinNeverEnds) ::close(pipeFds[1]);
    ::execve(argv[0], argv.data(), envp.data());
    ::_exit(127);
  }
  if (options.stdinNeverEnds) ::close(pipeFds[0]);

  Result r;
  int status = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  for (;;) {
    const pid_t done = ::waitpid(pid, &status, WNOHANG);
    if (done == pid) break;
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      ADD_FAILURE() << "vkrot did not finish within 20 s (waiting for stdin?)";
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  if (options.stdinNeverEnds) ::close(pipeFds[1]);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = readFile(outPath);
  r.err = readFile(errPath);
  return r;
}

std::string formatFloat(float v) {
  char buf[32];
  return std::string(buf, std::to_chars(buf, buf + sizeof buf, v).ptr);
}

// The numbers of each line of the tool's output that holds any, separated by spaces, tabs or
// commas (blank lines and '#' comments, which the tool passes through, are skipped).
std::vector<std::vector<double>> numbersByLine(const std::string& text) {
  std::vector<std::vector<double>> rows;
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    std::replace(line.begin(), line.end(), ',', ' ');
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::vector<double> row;
    std::istringstream tokens(line);
    std::string token;
    while (tokens >> token) {
      double v = 0;
      const auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), v);
      EXPECT_TRUE(ec == std::errc() && ptr == token.data() + token.size()) << "token " << token;
      row.push_back(v);
    }
    rows.push_back(row);
  }
  return rows;
}

std::vector<glm::vec3> randomPoints(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> coord(-100.0f, 100.0f);
  std::uniform_int_distribution<int> exponent(-20, 20);
  std::vector<glm::vec3> points;
  for (std::size_t i = 0; i < n; ++i) {
    const float scale = std::ldexp(1.0f, exponent(rng));
    points.emplace_back(coord(rng) * scale, coord(rng) * scale, coord(rng) * scale);
  }
  points.emplace_back(0, 0, 0);
  points.emplace_back(1, 0, 0);
  return points;
}

// The points as text, with the separators users write (so the tool must accept them all).
std::string pointsText(const std::vector<glm::vec3>& points) {
  static const char* kSeparators[][2] = {{" ", " "}, {",", ","}, {", ", ",\t"}, {"\t", "  "}};
  std::string text = "# x y z\n";
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto& sep = kSeparators[i % 4];
    text += formatFloat(points[i].x) + sep[0] + formatFloat(points[i].y) + sep[1] +
            formatFloat(points[i].z) + (i % 5 == 0 ? "\r\n" : "\n");
    if (i % 7 == 0) text += "\n";
  }
  return text;
}

// Each output line is p' within 8 FLT_EPSILON |p| of reference(p) computed in double.
template <class F>
void expectRotated(const std::string& output, const std::vector<glm::vec3>& points, F reference) {
  const auto rows = numbersByLine(output);
  ASSERT_EQ(rows.size(), points.size());
  double worst = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    ASSERT_EQ(rows[i].size(), 3u) << "line " << i + 1;
    const glm::dvec3 got(rows[i][0], rows[i][1], rows[i][2]);
    const glm::dvec3 p(points[i]);
    const double error = glm::length(got - reference(p));
    EXPECT_LE(error, kRotateTolerance * glm::length(p)) << "point " << i;
    if (glm::length(p) > 0) worst = std::max(worst, error / (FLT_EPSILON * glm::length(p)));
  }
  ::testing::Test::RecordProperty("max_error_eps", std::to_string(worst));
}

auto quatReference(double w, double x, double y, double z) {
  const auto q = vkrot::ref::quatFromWxyz<double>(w, x, y, z);
  return [q](const glm::dvec3& p) { return vkrot::test::rigidExact(q, glm::dvec3(0.0), p); };
}

auto axisAngleReference(glm::dvec3 axis, double radians) {
  return [=](const glm::dvec3& p) { return vkrot::test::rodriguesExact(axis, radians, p); };
}

constexpr double kDeg = std::numbers::pi / 180;

class Cli : public ::testing::Test {
 protected:
  Result run(const std::vector<std::string>& args, const RunOptions& options = {}) {
    return runVkrot(args, work_, capture_, options);
  }
  // Writes a file in the work directory; returns its name (relative: the tool runs there).
  std::string file(const std::string& name, const std::string& text) {
    writeFile(work_ / name, text);
    return name;
  }
  std::string contents(const std::string& name) const { return readFile(work_ / name); }
  bool exists(const std::string& name) const { return fs::exists(work_ / name); }
  std::vector<std::string> files() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(work_)) names.push_back(e.path().filename());
    std::sort(names.begin(), names.end());
    return names;
  }

  TempDir workDir_{"vkrot-cli"}, captureDir_{"vkrot-cli-capture"};
  fs::path work_ = workDir_.dir(), capture_ = captureDir_.dir();
};

// ---- rotate

using cliRotate = Cli;

TEST_F(cliRotate, QuatWxyzInBothFlagFormsWithNegativeValues) {
  const auto points = randomPoints(200, 1);
  const std::string in = file("in.xyz", pointsText(points));
  const auto spaced = run({"rotate", "--quat-wxyz", "-0.5,0.5,-0.5,0.5", in, "--backend", "cpu"});
  ASSERT_EQ(spaced.code, 0) << spaced.err;
  EXPECT_EQ(spaced.err, "");
  expectRotated(spaced.out, points, quatReference(-0.5, 0.5, -0.5, 0.5));
  const auto joined = run({"rotate", "--quat-wxyz=-0.5,0.5,-0.5,0.5", in, "--backend=cpu"});
  ASSERT_EQ(joined.code, 0) << joined.err;
  EXPECT_EQ(joined.out, spaced.out);
}

TEST_F(cliRotate, QuatXyzwPutsTheScalarLast) {
  const auto points = randomPoints(200, 2);
  const std::string in = file("in.xyz", pointsText(points));
  // x,y,z,w = (0.1, -0.7, 0.2, -0.3): not unit length, normalised by the tool.
  const auto spaced = run({"rotate", "--quat-xyzw", "0.1,-0.7,0.2,-0.3", in});
  ASSERT_EQ(spaced.code, 0) << spaced.err;
  expectRotated(spaced.out, points, quatReference(-0.3, 0.1, -0.7, 0.2));
  const auto joined = run({"rotate", in, "--quat-xyzw=0.1,-0.7,0.2,-0.3"});
  ASSERT_EQ(joined.code, 0) << joined.err;
  expectRotated(joined.out, points, quatReference(-0.3, 0.1, -0.7, 0.2));
}

TEST_F(cliRotate, AxisAngleDegreesInBothFlagForms) {
  const auto points = randomPoints(200, 3);
  const std::string in = file("in.xyz", pointsText(points));
  const auto spaced = run({"rotate", "--axis-angle-deg", "-1,2,-0.5,-37.5", in});
  ASSERT_EQ(spaced.code, 0) << spaced.err;
  expectRotated(spaced.out, points, axisAngleReference({-1, 2, -0.5}, -37.5 * kDeg));
  const auto joined = run({"rotate", "--axis-angle-deg=0,0,1,30", in});
  ASSERT_EQ(joined.code, 0) << joined.err;
  expectRotated(joined.out, points, axisAngleReference({0, 0, 1}, 30 * kDeg));
}

TEST_F(cliRotate, AxisAngleRadiansInBothFlagForms) {
  const auto points = randomPoints(200, 4);
  const std::string in = file("in.xyz", pointsText(points));
  const auto spaced = run({"rotate", "--axis-angle-rad", "0.3,-0.4,1.2,-2.5", in});
  ASSERT_EQ(spaced.code, 0) << spaced.err;
  expectRotated(spaced.out, points, axisAngleReference({0.3, -0.4, 1.2}, -2.5));
  const auto joined = run({"rotate", "--axis-angle-rad=-0.3,0.4,-1.2,-2.5", in});
  ASSERT_EQ(joined.code, 0) << joined.err;
  expectRotated(joined.out, points, axisAngleReference({-0.3, 0.4, -1.2}, -2.5));
}

TEST_F(cliRotate, StdinToStdout) {
  const auto points = randomPoints(100, 5);
  RunOptions options;
  options.stdinText = pointsText(points);
  const auto implicit = run({"rotate", "--axis-angle-deg", "1,1,1,120"}, options);
  ASSERT_EQ(implicit.code, 0) << implicit.err;
  expectRotated(implicit.out, points, axisAngleReference({1, 1, 1}, 120 * kDeg));
  const auto dash = run({"rotate", "--axis-angle-deg", "1,1,1,120", "-", "-o", "-"}, options);
  ASSERT_EQ(dash.code, 0) << dash.err;
  EXPECT_EQ(dash.out, implicit.out);
}

TEST_F(cliRotate, FileToFile) {
  const auto points = randomPoints(300, 6);
  const std::string in = file("in.xyz", pointsText(points));
  const auto r = run({"rotate", "--quat-wxyz", "0.9,0.1,-0.3,0.2", in, "-o", "out.xyz"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, "");
  expectRotated(contents("out.xyz"), points, quatReference(0.9, 0.1, -0.3, 0.2));
  // --output=FILE replaces an existing file; no temporary file is left behind.
  file("out2.xyz", "old\n");
  const auto r2 = run({"rotate", "--quat-wxyz", "0.9,0.1,-0.3,0.2", in, "--output=out2.xyz"});
  ASSERT_EQ(r2.code, 0) << r2.err;
  EXPECT_EQ(contents("out2.xyz"), contents("out.xyz"));
  EXPECT_EQ(files(), (std::vector<std::string>{"in.xyz", "out.xyz", "out2.xyz"}));
}

TEST_F(cliRotate, CpuBackendNeedsNoVulkanDriver) {
  const auto points = randomPoints(100, 7);
  const std::string in = file("in.xyz", pointsText(points));
  RunOptions noDriver;
  noDriver.env["VK_DRIVER_FILES"] = "/nonexistent";
  const auto cpu =
      run({"rotate", "--backend", "cpu", "--axis-angle-deg", "0,1,0,-90", in, "--check", "--stats"},
          noDriver);
  ASSERT_EQ(cpu.code, 0) << cpu.err;
  expectRotated(cpu.out, points, axisAngleReference({0, 1, 0}, -90 * kDeg));
  EXPECT_THAT(cpu.err, HasSubstr("CPU reference"));
  // The default, auto, falls back to the CPU fast path and says why under --verbose.
  const auto automatic = run({"rotate", "--axis-angle-deg", "0,1,0,-90", in, "-v"}, noDriver);
  ASSERT_EQ(automatic.code, 0) << automatic.err;
  expectRotated(automatic.out, points, axisAngleReference({0, 1, 0}, -90 * kDeg));
  EXPECT_THAT(automatic.err, HasSubstr("CPU fast path"));
  EXPECT_THAT(automatic.err, HasSubstr("no Vulkan driver"));
  // The same without a driver on the Vulkan backend: exit 4 and a message, no output.
  const auto vulkan =
      run({"rotate", "--backend", "vulkan", "--axis-angle-deg", "0,1,0,-90", in}, noDriver);
  EXPECT_EQ(vulkan.code, 4);
  EXPECT_EQ(vulkan.out, "");
  EXPECT_THAT(vulkan.err, StartsWith("vkrot: "));
  EXPECT_THAT(vulkan.err, HasSubstr("--backend cpu"));
}

TEST_F(cliRotate, VulkanBackendWithCheck) {
  const auto points = randomPoints(1000, 8);
  const std::string in = file("in.xyz", pointsText(points));
  const auto r =
      run({"rotate", "--backend", "vulkan", "--quat-wxyz", "0.5,-0.5,0.5,0.5", in, "--check"});
  ASSERT_EQ(r.code, 0) << r.err;
  expectRotated(r.out, points, quatReference(0.5, -0.5, 0.5, 0.5));
  // --check alone reports the deviation on stderr, within the documented bound.
  EXPECT_THAT(r.err, HasSubstr("max |result - exact|"));
  EXPECT_THAT(r.err, HasSubstr(": ok"));
}

TEST_F(cliRotate, StatsDescribeTheRun) {
  const auto points = randomPoints(500, 9);
  const std::string in = file("sample.xyz", pointsText(points));
  const auto r = run(
      {"rotate", "--axis-angle-deg", "0,0,1,30", "--check", "--stats", in, "-o", "rotated.xyz",
       "--backend", "vulkan"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, "");
  expectRotated(contents("rotated.xyz"), points, axisAngleReference({0, 0, 1}, 30 * kDeg));
  const std::string n = std::to_string(points.size());
  EXPECT_THAT(r.err, HasSubstr(n + " points"));
  EXPECT_THAT(r.err, HasSubstr("Vulkan: "));
  for (const char* word : {"backend", "read+parse", "rotate", "check", "write", "total",
                           "max |result - exact|", "sample.xyz", "rotated.xyz", "30 deg"}) {
    EXPECT_THAT(r.err, HasSubstr(word));
  }
  const auto verbose =
      run({"rotate", "--axis-angle-deg", "0,0,1,30", "-v", in, "--backend", "cpu"});
  ASSERT_EQ(verbose.code, 0);
  EXPECT_THAT(verbose.err, HasSubstr("CPU reference"));
  EXPECT_THAT(
      run({"rotate", "--axis-angle-deg", "0,0,1,30", "--verbose", in, "--backend", "cpu"}).err,
      HasSubstr("read+parse"));
}

TEST_F(cliRotate, EmptyInputGivesEmptyOutputAndCommentsPassThrough) {
  const std::string in = file("empty.xyz", "");
  const auto r = run({"rotate", "--axis-angle-deg", "0,0,1,30", in, "--backend", "cpu"});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, "");
  // Comment and blank lines, and columns after z, are kept as they were.
  const std::string comments = file("comments.xyz", "# nothing\n\n1 0 0 7 extra\n");
  const auto c = run({"rotate", "--axis-angle-deg", "0,0,1,90", comments, "--backend", "cpu"});
  EXPECT_EQ(c.code, 0) << c.err;
  EXPECT_THAT(c.out, StartsWith("# nothing\n\n"));
  EXPECT_THAT(c.out, ::testing::EndsWith(" 0 7 extra\n"));
}

TEST_F(cliRotate, DoesNotReadStdinWhenAFileIsGiven) {
  const std::string in = file("in.xyz", "1 2 3\n");
  RunOptions openStdin;
  openStdin.stdinNeverEnds = true;
  const auto r = run({"rotate", "--axis-angle-deg", "0,0,1,90", in, "--backend", "cpu"}, openStdin);
  EXPECT_EQ(r.code, 0) << r.err;
  expectRotated(r.out, {glm::vec3(1, 2, 3)}, axisAngleReference({0, 0, 1}, 90 * kDeg));
}

// ---- slerp

using cliSlerp = Cli;

// Each output line (w x y z) within the documented slerp accuracy of the double reference.
void expectSlerp(const std::string& output, const std::vector<glm::dquat>& expected) {
  const auto rows = numbersByLine(output);
  ASSERT_EQ(rows.size(), expected.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    ASSERT_EQ(rows[i].size(), 4u) << "line " << i + 1;
    const glm::dvec4 got(rows[i][1], rows[i][2], rows[i][3], rows[i][0]);  // x y z w
    const glm::dvec4 want(expected[i].x, expected[i].y, expected[i].z, expected[i].w);
    const double angle = 2 * std::atan2(glm::length(got - want), glm::length(got + want));
    EXPECT_LE(angle, kSlerpAngleTolerance) << "line " << i + 1;
    EXPECT_LE(std::fabs(glm::length(got) - 1), kSlerpNormTolerance) << "line " << i + 1;
  }
}

std::vector<glm::dquat> slerpReference(const glm::dquat& q0, const glm::dquat& q1,
                                       const std::vector<double>& ts, SlerpPath path) {
  std::vector<glm::dquat> out;
  for (double t : ts) out.push_back(vkrot::test::slerpExact(q0, q1, t, path == SlerpPath::Shortest));
  return out;
}

TEST_F(cliSlerp, OneArcPrintsOneQuaternionPerT) {
  const auto q0 = vkrot::ref::quatFromWxyz<double>(0.9, -0.1, 0.3, 0.2);
  const auto q1 = vkrot::ref::quatFromWxyz<double>(-0.2, 0.7, 0.1, -0.5);
  const std::vector<double> ts = {-0.5, 0, 0.25, 0.5, 1, 1.5};
  const auto r = run({"slerp", "--from-wxyz", "0.9,-0.1,0.3,0.2", "--to-wxyz", "-0.2,0.7,0.1,-0.5",
                      "--t", "-0.5,0,0.25,0.5,1,1.5"});
  ASSERT_EQ(r.code, 0) << r.err;
  expectSlerp(r.out, slerpReference(q0, q1, ts, SlerpPath::Shortest));
  // The = forms and scalar-last flags give the same arc.
  const auto r2 = run({"slerp", "--from-xyzw=-0.1,0.3,0.2,0.9", "--to-xyzw=0.7,0.1,-0.5,-0.2",
                       "--t=-0.5,0,0.25,0.5,1,1.5", "--backend", "cpu", "--check", "--stats"});
  ASSERT_EQ(r2.code, 0) << r2.err;
  expectSlerp(r2.out, slerpReference(q0, q1, ts, SlerpPath::Shortest));
  EXPECT_THAT(r2.err, HasSubstr("6 values of t on one arc"));
  EXPECT_THAT(r2.err, HasSubstr("max angle to the exact (double) slerp"));
  EXPECT_THAT(r2.err, HasSubstr(": ok"));
}

TEST_F(cliSlerp, DirectPathDoesNotFlip) {
  // dot(q0, q1) < 0: shortest negates q1, direct does not; the two results differ.
  const auto q0 = vkrot::ref::quatFromWxyz<double>(1, 0, 0, 0);
  const auto q1 = vkrot::ref::quatFromWxyz<double>(-0.6, 0, 0.8, 0);
  const std::vector<double> ts = {0.25, 0.5};
  const std::vector<std::string> args = {"slerp",        "--from-wxyz", "1,0,0,0", "--to-wxyz",
                                         "-0.6,0,0.8,0", "--t",         "0.25,0.5"};
  const auto shortest = run(args);
  ASSERT_EQ(shortest.code, 0) << shortest.err;
  expectSlerp(shortest.out, slerpReference(q0, q1, ts, SlerpPath::Shortest));
  auto directArgs = args;
  directArgs.push_back("--direct");
  const auto direct = run(directArgs);
  ASSERT_EQ(direct.code, 0) << direct.err;
  expectSlerp(direct.out, slerpReference(q0, q1, ts, SlerpPath::Direct));
  EXPECT_NE(direct.out, shortest.out);
}

TEST_F(cliSlerp, ElementWiseFromAFile) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-1, 1);
  std::string text = "# w0 x0 y0 z0 w1 x1 y1 z1 t\n";
  std::vector<glm::dquat> expected;
  for (int i = 0; i < 300; ++i) {
    float v[9];
    for (float& x : v) x = u(rng);
    v[8] = u(rng) * 1.5f + 0.5f;  // t in [-1, 2]
    for (int c = 0; c < 9; ++c) text += formatFloat(v[c]) + (c == 8 ? "\n" : c % 2 ? "," : " ");
    expected.push_back(vkrot::test::slerpExact(vkrot::ref::quatFromWxyz<double>(v[0], v[1], v[2], v[3]),
                                               vkrot::ref::quatFromWxyz<double>(v[4], v[5], v[6], v[7]),
                                               double(v[8]), true));
  }
  const std::string in = file("pairs.txt", text);
  const auto r = run({"slerp", in, "-o", "out.txt", "--check"});
  ASSERT_EQ(r.code, 0) << r.err;
  expectSlerp(contents("out.txt"), expected);
  EXPECT_THAT(r.err, HasSubstr("ok"));
}

TEST_F(cliSlerp, ElementWiseFromStdinScalarLast) {
  RunOptions options;
  // x0 y0 z0 w0 x1 y1 z1 w1 t: identity to 90 deg about z, halfway, and a non-unit pair.
  options.stdinText = "0 0 0 1  0 0 0.70710678 0.70710678  0.5\n0 0 0 2  0 3 0 0  0.25\n";
  const auto r = run({"slerp", "--xyzw", "--backend", "cpu"}, options);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto id = vkrot::ref::quatFromXyzw<double>(0, 0, 0, 1);
  const std::vector<glm::dquat> expected = {
      vkrot::test::slerpExact(id, vkrot::ref::quatFromXyzw<double>(0, 0, 0.70710678f, 0.70710678f), 0.5, true),
      vkrot::test::slerpExact(id, vkrot::ref::quatFromXyzw<double>(0, 3, 0, 0), 0.25, true)};
  // --xyzw also writes x y z w.
  const auto rows = numbersByLine(r.out);
  ASSERT_EQ(rows.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    ASSERT_EQ(rows[i].size(), 4u);
    const glm::dvec4 got(rows[i][0], rows[i][1], rows[i][2], rows[i][3]);
    const glm::dvec4 want(expected[i].x, expected[i].y, expected[i].z, expected[i].w);
    EXPECT_LE(2 * std::atan2(glm::length(got - want), glm::length(got + want)),
              kSlerpAngleTolerance);
  }
}

TEST_F(cliSlerp, RejectsBadUse) {
  const std::string in = file("pairs.txt", "1 0 0 0 0 0 0 1 0.5\n\n0 0 0 0 1 0 0 0 0.5\n");
  const auto zero = run({"slerp", in, "--backend", "cpu"});
  EXPECT_EQ(zero.code, 3);
  EXPECT_THAT(zero.err, HasSubstr("pairs.txt:3"));
  EXPECT_THAT(zero.err, HasSubstr("zero quaternion"));
  EXPECT_EQ(zero.out, "");

  const auto short9 = run({"slerp", file("short.txt", "1 0 0 0 0 0 0 1\n"), "--backend", "cpu"});
  EXPECT_EQ(short9.code, 3);
  EXPECT_THAT(short9.err, HasSubstr("short.txt:1: expected 9 numbers"));

  const auto noTo = run({"slerp", "--from-wxyz", "1,0,0,0", "--t", "0.5"});
  EXPECT_EQ(noTo.code, 2);
  EXPECT_THAT(noTo.err, HasSubstr("--to-wxyz"));

  const auto both =
      run({"slerp", "--from-wxyz", "1,0,0,0", "--to-wxyz", "0,1,0,0", "--t", "0.5", in});
  EXPECT_EQ(both.code, 2);
  EXPECT_THAT(both.err, HasSubstr("pairs.txt"));

  for (const char* t : {"0,,1", "0,x", "", "1e39", "nan"}) {
    const auto bad =
        run({"slerp", "--from-wxyz", "1,0,0,0", "--to-wxyz", "0,1,0,0", std::string("--t=") + t});
    EXPECT_EQ(bad.code, 2) << t;
    EXPECT_THAT(bad.err, HasSubstr("--t")) << t;
    EXPECT_EQ(bad.out, "") << t;
  }
  const auto zeroFrom =
      run({"slerp", "--from-wxyz", "0,0,0,0", "--to-wxyz", "0,1,0,0", "--t", "1"});
  EXPECT_EQ(zeroFrom.code, 2);
  EXPECT_THAT(zeroFrom.err, HasSubstr("--from-wxyz"));
}

// ---- devices

using cliDevices = Cli;

TEST_F(cliDevices, ListsDevicesAndMarksTheChosenOne) {
  const auto devices = vkrot::listDevices();
  ASSERT_FALSE(devices.empty());
  const auto r = run({"devices"});
  ASSERT_EQ(r.code, 0) << r.err;
  for (const auto& d : devices) {
    EXPECT_THAT(r.out, HasSubstr(d.name));
    if (d.chosen) {
      EXPECT_THAT(r.out, HasSubstr("* " + std::to_string(d.index) + "  " + d.name));
    }
    if (!d.usable) {
      EXPECT_THAT(r.out, HasSubstr(d.rejected));
    }
  }
  for (const char* field : {"maxStorageBufferRange", "maxWorkGroupCount", "subgroup size",
                            "device-local memory", "driver", "Vulkan 1."}) {
    EXPECT_THAT(r.out, HasSubstr(field));
  }
}

TEST_F(cliDevices, SelectorPicksOrFails) {
  const auto byIndex = run({"devices", "--device", "0"});
  ASSERT_EQ(byIndex.code, 0) << byIndex.err;
  EXPECT_THAT(byIndex.out, HasSubstr("\n* 0  "));
  const auto none = run({"devices", "--device=no-such-device-name"});
  EXPECT_EQ(none.code, 4);
  EXPECT_THAT(none.err, HasSubstr("no-such-device-name"));
  // A selector that matches nothing also stops rotate, before any output.
  const auto rotate = run({"rotate", "--device", "no-such-device-name", "--axis-angle-deg",
                           "0,0,1,30", file("in.xyz", "1 2 3\n")});
  EXPECT_EQ(rotate.code, 4);
  EXPECT_EQ(rotate.out, "");
}

TEST_F(cliDevices, NoDriverIsAClearFailure) {
  RunOptions noDriver;
  noDriver.env["VK_DRIVER_FILES"] = "/nonexistent";
  const auto r = run({"devices"}, noDriver);
  EXPECT_EQ(r.code, 4);
  EXPECT_THAT(r.out, HasSubstr("CPU fast path (--backend cpu-fast; auto without a hardware GPU): "
                               "CPU fast path ("));
  EXPECT_THAT(r.err, StartsWith("vkrot: "));
  EXPECT_TRUE(r.err.find("mesa-vulkan-drivers") != std::string::npos ||
              r.err.find("no Vulkan") != std::string::npos)
      << r.err;
  const auto cpu = run({"devices", "--backend", "cpu"}, noDriver);
  EXPECT_EQ(cpu.code, 0) << cpu.err;
  EXPECT_THAT(cpu.out, HasSubstr("CPU reference"));
}

// ---- malformed input and usage errors: exit code, one-line message, and no output

using cliErrors = Cli;

struct BadInput {
  const char* name;
  const char* text;
  const char* where;  // how the message must start, after "vkrot: "
};

// Named in test listings (and so in ctest, which turns "/3  # GetParam() = X" into "/X").
void PrintTo(const BadInput& c, std::ostream* os) {
  *os << c.name;
}

class cliMalformedInput : public Cli, public ::testing::WithParamInterface<BadInput> {};

TEST_P(cliMalformedInput, IsRejectedWithNoOutput) {
  const BadInput& c = GetParam();
  const std::string in = file("points.xyz", c.text);
  file("target.xyz", "keep me\n");
  const auto toFile = run({"rotate", "--axis-angle-deg", "0,0,1,30", in, "-o", "target.xyz"});
  EXPECT_EQ(toFile.code, 3);
  EXPECT_THAT(toFile.err, StartsWith(std::string("vkrot: ") + c.where));
  EXPECT_EQ(std::count(toFile.err.begin(), toFile.err.end(), '\n'), 1) << toFile.err;
  EXPECT_EQ(contents("target.xyz"), "keep me\n");
  EXPECT_EQ(files(), (std::vector<std::string>{"points.xyz", "target.xyz"}));

  const auto newFile = run({"rotate", "--axis-angle-deg", "0,0,1,30", in, "-o", "new.xyz"});
  EXPECT_EQ(newFile.code, 3);
  EXPECT_FALSE(exists("new.xyz"));

  const auto toStdout = run({"rotate", "--quat-wxyz", "1,0,0,0", in, "--backend", "cpu"});
  EXPECT_EQ(toStdout.code, 3);
  EXPECT_EQ(toStdout.out, "");
}

INSTANTIATE_TEST_SUITE_P(
    cli, cliMalformedInput,
    ::testing::Values(
        BadInput{"TwoNumbers", "1 2 3\n4 5\n",
                 "points.xyz: line 2: expected three numbers x y z, found 2"},
        BadInput{"Word", "1 2 3\n\n1 two 3\n", "points.xyz: line 3: y is \"two\", not a number"},
        BadInput{"TrailingJunk", "1 2 3\n1.5x 2 3\n", "points.xyz: line 2: x is \"1.5x\""},
        BadInput{"OutOfDoubleRange", "1 2 1e400\n",
                 "points.xyz: line 1: z is \"1e400\", out of range for double"},
        BadInput{"NaN", "1 2 3\r\nnan 2 3\r\n", "points.xyz: line 2: x is \"nan\": coordinates must be finite"},
        BadInput{"Inf", "1 inf 3\n", "points.xyz: line 1: y is \"inf\": coordinates must be finite"},
        BadInput{"EmptyField", "1,,2,3\n", "points.xyz: line 1: y is \"\", not a number"},
        BadInput{"TruncatedBinaryPly",
                 "ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\n"
                 "property float y\nproperty float z\nend_header\n0123456789abcdefghij",
                 "points.xyz: byte offset"},
        BadInput{"NanInAsciiPly",
                 "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\n"
                 "property float y\nproperty float z\nend_header\n1 2 3\n1 nan 3\n",
                 "points.xyz: line 9"}));

struct BadUsage {
  const char* name;
  std::vector<std::string> args;  // "in.xyz" exists
  std::vector<const char*> mentions;
};

void PrintTo(const BadUsage& c, std::ostream* os) {
  *os << c.name;
}

class cliUsageError : public Cli, public ::testing::WithParamInterface<BadUsage> {};

TEST_P(cliUsageError, NamesTheFlagAndWritesNothing) {
  const BadUsage& c = GetParam();
  file("in.xyz", "1 2 3\n");
  file("target.xyz", "keep me\n");
  auto args = c.args;
  args.insert(args.end(), {"-o", "target.xyz"});
  const auto r = run(args);
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, StartsWith("vkrot: "));
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  for (const char* m : c.mentions) EXPECT_THAT(r.err, HasSubstr(m));
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(contents("target.xyz"), "keep me\n");
  EXPECT_EQ(files(), (std::vector<std::string>{"in.xyz", "target.xyz"}));
}

INSTANTIATE_TEST_SUITE_P(
    cli, cliUsageError,
    ::testing::Values(
        BadUsage{"NoRotation",
                 {"rotate", "in.xyz"},
                 {"--quat-wxyz", "--quat-xyzw", "--axis-angle-deg", "--axis-angle-rad"}},
        BadUsage{"TwoRotations",
                 {"rotate", "in.xyz", "--quat-wxyz", "1,0,0,0", "--axis-angle-deg", "0,0,1,30"},
                 {"--quat-wxyz and --axis-angle-deg"}},
        BadUsage{
            "EmptyRotationJoined", {"rotate", "in.xyz", "--quat-wxyz="}, {"--quat-wxyz", "empty"}},
        BadUsage{
            "EmptyRotation", {"rotate", "in.xyz", "--quat-wxyz", ""}, {"--quat-wxyz", "empty"}},
        BadUsage{"ThreeComponents",
                 {"rotate", "in.xyz", "--quat-wxyz", "1,0,0"},
                 {"--quat-wxyz", "found 3"}},
        BadUsage{"ZeroQuaternion",
                 {"rotate", "in.xyz", "--quat-xyzw", "0,0,0,0"},
                 {"--quat-xyzw", "zero"}},
        BadUsage{"NaNQuaternion",
                 {"rotate", "in.xyz", "--quat-wxyz", "nan,0,0,1"},
                 {"--quat-wxyz", "'nan'"}},
        BadUsage{"InfQuaternion",
                 {"rotate", "in.xyz", "--quat-wxyz=1,0,inf,0"},
                 {"--quat-wxyz", "'inf'"}},
        BadUsage{"ZeroAxis",
                 {"rotate", "in.xyz", "--axis-angle-deg", "0,0,0,45"},
                 {"--axis-angle-deg", "zero axis"}},
        BadUsage{"WordInAngle",
                 {"rotate", "in.xyz", "--axis-angle-rad", "0,0,1,x"},
                 {"--axis-angle-rad", "'x'"}},
        BadUsage{"UnknownFlag",
                 {"rotate", "in.xyz", "--axis-angle-deg", "0,0,1,30", "--frobnicate"},
                 {"--frobnicate"}},
        BadUsage{"UnknownBackend",
                 {"rotate", "in.xyz", "--axis-angle-deg", "0,0,1,30", "--backend", "metal"},
                 {"--backend", "'metal'"}},
        BadUsage{"MissingValue", {"rotate", "in.xyz", "--axis-angle-deg"}, {"--axis-angle-deg"}},
        BadUsage{"UnknownCommand", {"frobnicate"}, {"unknown command 'frobnicate'"}},
        BadUsage{"NoCommand", {}, {"command"}}));

TEST_F(cliErrors, ReadAndWriteErrorsNameTheFileAndReason) {
  const auto missing = run({"rotate", "--axis-angle-deg", "0,0,1,30", "missing.xyz"});
  EXPECT_EQ(missing.code, 1);
  EXPECT_THAT(missing.err, HasSubstr("missing.xyz"));
  EXPECT_THAT(missing.err, HasSubstr("No such file or directory"));
  fs::create_directory(work_ / "adir");
  const auto dir = run({"rotate", "--axis-angle-deg", "0,0,1,30", "adir"});
  EXPECT_EQ(dir.code, 1);
  EXPECT_THAT(dir.err, HasSubstr("adir"));
  EXPECT_THAT(dir.err, HasSubstr("Is a directory"));
  const auto noDir = run({"rotate", "--axis-angle-deg", "0,0,1,30", file("in.xyz", "1 2 3\n"), "-o",
                          "no/such/dir/out.xyz", "--backend", "cpu"});
  EXPECT_EQ(noDir.code, 1);
  EXPECT_THAT(noDir.err, HasSubstr("no/such/dir/out.xyz"));
  EXPECT_EQ(noDir.out, "");
}

TEST_F(cliErrors, HugeCoordinatesThatOverflowAreRejected) {
  const std::string in = file("big.xyz", "1 2 3\n3e38 3e38 3e38\n");
  const auto r = run({"rotate", "--axis-angle-deg", "1,1,0,90", in, "--backend", "cpu"});
  EXPECT_EQ(r.code, 3);
  EXPECT_THAT(r.err, HasSubstr("big.xyz: line 2"));
  EXPECT_EQ(r.out, "");
}

// ---- point-cloud files: transforms, formats, pipes

using cliFiles = Cli;

// The numbers of each output line as points, within 8 eps |p| + float output rounding of
// R p + t of the pose in long double (the oracle of tests/support/double_reference.hpp).
void expectPose(const std::string& output, const std::vector<glm::vec3>& points,
                const vkrot::Pose& pose) {
  const auto rows = numbersByLine(output);
  ASSERT_EQ(rows.size(), points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    ASSERT_EQ(rows[i].size(), 3u);
    const glm::dvec3 want = vkrot::test::rigidExact(pose.rotation, pose.translation, glm::dvec3(points[i]));
    const double bound = 9 * FLT_EPSILON * glm::length(glm::dvec3(points[i])) +
                         2 * FLT_EPSILON * (glm::length(pose.translation) + glm::length(want));
    EXPECT_LE(glm::length(glm::dvec3(rows[i][0], rows[i][1], rows[i][2]) - want), bound)
        << "point " << i;
  }
}

TEST_F(cliFiles, MatrixEulerCentreTranslateInverseMatchPoseInDouble) {
  const auto points = randomPoints(300, 21);
  const std::string in = file("in.xyz", pointsText(points));
  const auto q = vkrot::ref::normalize(vkrot::ref::quatFromWxyz(0.8, -0.2, 0.4, 0.1));
  const vkrot::Pose pose = vkrot::Pose::fromRotation(q, glm::dvec3(5, -6, 7));
  const auto m = pose.toMatrix();
  std::string matrix;
  for (double v : m) matrix += (matrix.empty() ? "" : ",") + std::to_string(v);
  // std::to_string has 6 decimals: the tool checks orthonormality within 1e-6 and the result
  // is the matrix's own rotation, so compare with the pose of the printed matrix.
  std::vector<double> printed;
  for (double v : m) printed.push_back(std::stod(std::to_string(v)));
  const auto fromPrinted = vkrot::Pose::fromMatrix(printed);
  const auto matrixRun = run({"rotate", "--matrix", matrix, in});
  ASSERT_EQ(matrixRun.code, 0) << matrixRun.err;
  expectPose(matrixRun.out, points, fromPrinted);

  vkrot::ref::EulerSequence zyx;
  ASSERT_TRUE(vkrot::ref::parseEulerSequence("zyx", true, zyx));
  const double d = std::numbers::pi / 180;
  const auto euler = vkrot::Pose::fromEuler(zyx, glm::dvec3(30 * d, -20 * d, 45 * d));
  const auto intrinsic = run({"rotate", "--euler-deg", "zyx:30,-20,45", in, "--backend", "cpu"});
  ASSERT_EQ(intrinsic.code, 0) << intrinsic.err;
  expectPose(intrinsic.out, points, euler);
  // Intrinsic z-y'-x'' (a, b, c) is extrinsic x-y-z (c, b, a).
  const auto extrinsic = run({"rotate", "--euler-rad", "e:XYZ:" + std::to_string(45 * d) + "," +
                                                           std::to_string(-20 * d) + "," +
                                                           std::to_string(30 * d),
                              in, "--backend", "cpu"});
  ASSERT_EQ(extrinsic.code, 0) << extrinsic.err;
  expectPose(extrinsic.out, points, euler);

  const auto rz = vkrot::ref::quatFromWxyz(std::cos(M_PI / 4), 0.0, 0.0, std::sin(M_PI / 4));
  vkrot::Pose centred = vkrot::Pose::aboutCenter(rz, glm::dvec3(1, 2, 3));
  centred.translation += glm::dvec3(10, 0, 0);
  const auto about = run({"rotate", "--axis-angle-deg", "0,0,1,90", "--center", "1,2,3",
                          "--translate", "10,0,0", in});
  ASSERT_EQ(about.code, 0) << about.err;
  expectPose(about.out, points, centred);
  const auto inverse = run({"rotate", "--axis-angle-deg", "0,0,1,90", "--center", "1,2,3",
                            "--translate", "10,0,0", "--inverse", in});
  ASSERT_EQ(inverse.code, 0) << inverse.err;
  expectPose(inverse.out, points, centred.inverse());
}

TEST_F(cliFiles, BadTransformFlagsSayWhy) {
  const std::string in = file("in.xyz", "1 2 3\n");
  const auto scaled = run({"rotate", "--matrix", "2,0,0,0,1,0,0,0,1", in});
  EXPECT_EQ(scaled.code, 2);
  EXPECT_THAT(scaled.err, HasSubstr("--matrix: Pose::fromMatrix"));
  const auto three = run({"rotate", "--matrix", "1,0,0", in});
  EXPECT_EQ(three.code, 2);
  EXPECT_THAT(three.err, HasSubstr("expected 9 (3x3) or 16 (4x4)"));
  const auto seq = run({"rotate", "--euler-deg", "zzx:1,2,3", in});
  EXPECT_EQ(seq.code, 2);
  EXPECT_THAT(seq.err, HasSubstr("not an axis sequence"));
  const auto format = run({"rotate", "--quat-wxyz", "1,0,0,0", "--format", "las", in});
  EXPECT_EQ(format.code, 2);
  EXPECT_THAT(format.err, HasSubstr("--format"));
  RunOptions piped;
  piped.stdinText = "1 2 3\n";
  const auto centroid = run({"rotate", "--quat-wxyz", "1,0,0,0", "--center", "centroid"}, piped);
  EXPECT_EQ(centroid.code, 2);
  EXPECT_THAT(centroid.err, HasSubstr("needs the input as a file"));
  const auto deskew = run({"rotate", "--start-quat-wxyz", "1,0,0,0", "--end-quat-wxyz",
                           "0,0,0,1", "--time-property", "t"},
                          piped);
  EXPECT_EQ(deskew.code, 2);
  EXPECT_THAT(deskew.err, HasSubstr("--time-range"));
  EXPECT_EQ(files(), (std::vector<std::string>{"in.xyz"}));
}

TEST_F(cliFiles, PlyThroughPipesInAnyEncoding) {
  RunOptions piped;
  piped.stdinText =
      "ply\nformat ascii 1.0\ncomment kept\nelement vertex 2\nproperty double x\n"
      "property double y\nproperty double z\nproperty uchar red\nelement face 1\n"
      "property list uchar int vertex_indices\nend_header\n4000010 -3 0 5\n4000000.001 2 3 6\n"
      "3 0 1 1\n";
  const auto binary = run({"rotate", "--axis-angle-deg", "0,0,1,90", "--format", "binary"}, piped);
  ASSERT_EQ(binary.code, 0) << binary.err;
  EXPECT_THAT(binary.out, StartsWith("ply\nformat binary_little_endian 1.0\ncomment kept\n"));
  piped.stdinText = binary.out;
  const auto ascii = run({"rotate", "--axis-angle-deg", "0,0,1,-90", "--format", "ascii", "-", "-o",
                          "back.ply", "--chunk-points", "1"},
                         piped);
  ASSERT_EQ(ascii.code, 0) << ascii.err;
  const auto rows = numbersByLine(contents("back.ply").substr(contents("back.ply").find("end_header\n") + 11));
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_NEAR(rows[1][0], 4000000.001, 1e-6);
  EXPECT_NEAR(rows[1][1], 2, 1e-6);
  EXPECT_EQ(rows[1][3], 6);
  EXPECT_EQ(rows[2], (std::vector<double>{3, 0, 1, 1}));
}

TEST_F(cliFiles, DeskewAnXyzColumnWithAGivenTimeRange) {
  // Rotation from identity to 90 deg about z over t in [0, 10]: the point at t = 5 turns by 45.
  const std::string in = file("scan.xyz", "x y z t\n1 0 0 0\n1 0 0 5\n1 0 0 10\n");
  for (const char* backend : {"vulkan", "cpu-fast", "cpu"}) {
    SCOPED_TRACE(backend);
    // --check compares with the CPU reference and reports the de-skew bound.
    const auto r = run({"rotate", "--start-quat-wxyz", "1,0,0,0", "--end-quat-wxyz",
                        "0.70710678118654752,0,0,0.70710678118654752", "--end-translate", "0,0,2",
                        "--time-property", "t", "--time-range", "0,10", in, "--backend", backend,
                        "--check"});
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_THAT(r.err, HasSubstr("bound 14.7: ok"));
    const auto rows = numbersByLine(r.out.substr(r.out.find('\n') + 1));
    ASSERT_EQ(rows.size(), 3u);
    const double h = std::sqrt(0.5);
    const std::vector<glm::dvec3> want = {{1, 0, 0}, {h, h, 1}, {0, 1, 2}};
    for (std::size_t i = 0; i < 3; ++i) {
      EXPECT_LE(glm::length(glm::dvec3(rows[i][0], rows[i][1], rows[i][2]) - want[i]), 1e-6) << i;
    }
  }
}

// XYZ text written as PLY: the points read back with vkrot's PLY reader, each within
// 8 FLT_EPSILON |p| of the rotation in double (the device's float result is stored as float
// unchanged: float32 text in, float properties out).
void expectPlyRotated(const std::string& ply, const std::vector<glm::vec3>& points,
                      const std::function<glm::dvec3(const glm::dvec3&)>& reference) {
  EXPECT_THAT(ply, HasSubstr("\nelement vertex " + std::to_string(points.size()) +
                             "\nproperty float x\nproperty float y\nproperty float z\n"
                             "end_header\n"));
  const auto got = vkrot::test::readAll(ply, 1 << 16).positions;
  ASSERT_EQ(got.size(), points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const glm::dvec3 p(points[i]);
    ASSERT_LE(glm::length(got[i] - reference(p)), kRotateTolerance * glm::length(p)) << "point " << i;
  }
}

TEST_F(cliFiles, XyzToPlyFromStdinAndFromAFile) {
  const auto points = randomPoints(300'000, 31);
  const std::string text = pointsText(points);
  RunOptions piped;
  piped.stdinText = text;
  const auto reference = quatReference(0.9, 0.1, -0.3, 0.2);
  const auto toStdout = run({"rotate", "--quat-wxyz", "0.9,0.1,-0.3,0.2", "--format", "binary"},
                            piped);
  ASSERT_EQ(toStdout.code, 0) << toStdout.err;
  EXPECT_THAT(toStdout.out, StartsWith("ply\nformat binary_little_endian 1.0\n"
                                       "comment written by vkrot from XYZ text on standard input\n"));
  expectPlyRotated(toStdout.out, points, reference);

  const std::string in = file("in.xyz", text);
  for (const char* format : {"binary_big_endian", "ascii"}) {
    SCOPED_TRACE(format);
    const auto toFile = run({"rotate", "--quat-wxyz", "0.9,0.1,-0.3,0.2", "--format", format, in,
                             "-o", "out.ply", "--stats"});
    ASSERT_EQ(toFile.code, 0) << toFile.err;
    EXPECT_THAT(toFile.err, HasSubstr(std::string("xyz -> ply ") + format));
    EXPECT_THAT(contents("out.ply"), StartsWith(std::string("ply\nformat ") + format + " 1.0\n" +
                                                "comment written by vkrot from the XYZ file in.xyz\n"));
    expectPlyRotated(contents("out.ply"), points, reference);
  }
  EXPECT_EQ(files(), (std::vector<std::string>{"in.xyz", "out.ply"}));
}

TEST_F(cliFiles, XyzToPlyErrorsLeaveNoOutput) {
  std::string text = "x y z intensity\n";
  for (int i = 0; i < 50'000; ++i) text += std::to_string(i) + " 1 2 " + std::to_string(i % 7) + "\n";
  const std::string good = file("in.xyz", text);
  const std::string bad = file("bad.xyz", text + "1 2 3 high\n");
  const std::vector<std::string> args = {"rotate", "--axis-angle-deg", "0,0,1,30", "--format",
                                         "binary", "--backend", "cpu"};
  auto with = [&](std::vector<std::string> more) {
    std::vector<std::string> all = args;
    all.insert(all.end(), more.begin(), more.end());
    return all;
  };
  // Bad data after 50,000 good lines: nothing reaches standard output or an -o target.
  const auto toStdout = run(with({bad}));
  EXPECT_EQ(toStdout.code, 3);
  EXPECT_EQ(toStdout.err, "vkrot: bad.xyz: line 50002: column \"intensity\" is \"high\", not a number\n");
  EXPECT_EQ(toStdout.out, "");
  file("target.ply", "keep me");
  const auto toFile = run(with({bad, "-o", "target.ply"}));
  EXPECT_EQ(toFile.code, 3);
  EXPECT_EQ(contents("target.ply"), "keep me");
  // A full disk when the PLY is written.
  const auto full = run(with({good, "-o", "/dev/full"}));
  EXPECT_EQ(full.code, 1);
  EXPECT_THAT(full.err, HasSubstr("No space left on device"));
  // The temporary file cannot grow (a file size limit stands in for a full $TMPDIR).
  fs::create_directory(work_ / "spool");
  RunOptions limited;
  limited.fileSizeLimit = 256 * 1024;  // the spool needs 32 bytes a point: 1.6 MB
  limited.env["TMPDIR"] = (work_ / "spool").string();
  const auto spoolFull = run(with({good, "-o", "new.ply"}), limited);
  EXPECT_EQ(spoolFull.code, 1);
  EXPECT_THAT(spoolFull.err, HasSubstr("a temporary file in " + (work_ / "spool").string() +
                                       ": write failed: File too large"));
  EXPECT_EQ(std::count(spoolFull.err.begin(), spoolFull.err.end(), '\n'), 1) << spoolFull.err;
  EXPECT_FALSE(exists("new.ply"));
  EXPECT_TRUE(fs::is_empty(work_ / "spool"));
  EXPECT_EQ(files(), (std::vector<std::string>{"bad.xyz", "in.xyz", "spool", "target.ply"}));
}

// ---- PLY files in the header shapes of common writers (support/ply_shapes.hpp), through the tool

struct WriterShape {
  const char* name;
  vkrot::test::PlyFile (*make)();
  const char* convertTo;  // another encoding to write it in
};

void PrintTo(const WriterShape& c, std::ostream* os) {
  *os << c.name;
}

class cliWriterShape : public Cli, public ::testing::WithParamInterface<WriterShape> {};

// Where x, y, z, nx, ny, nz are in a vertex row (the shapes' vertices have no list property).
std::array<std::size_t, 6> pointColumns(const vkrot::test::PlyElem& vertex) {
  std::array<std::size_t, 6> at{};
  const char* names[] = {"x", "y", "z", "nx", "ny", "nz"};
  for (std::size_t c = 0; c < 6; ++c) {
    const auto it = std::find_if(vertex.props.begin(), vertex.props.end(),
                                 [&](const auto& p) { return p.name == names[c]; });
    EXPECT_NE(it, vertex.props.end()) << names[c];
    at[c] = static_cast<std::size_t>(it - vertex.props.begin());
  }
  return at;
}

// The shape with seeded random positions (|x|, |y|, |z| < 50) and unit normals, stored exactly
// in their property types, so that the transform changes every one of them.
vkrot::test::PlyFile scattered(vkrot::test::PlyFile f, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> coord(-50, 50);
  vkrot::test::PlyElem& vertex = f.elements.at(0);
  EXPECT_EQ(vertex.name, "vertex");
  const auto at = pointColumns(vertex);
  const bool isFloat = vertex.props[at[0]].type == "float";
  for (auto& row : vertex.rows) {
    glm::dvec3 p(coord(rng), coord(rng), coord(rng));
    glm::dvec3 n = glm::normalize(glm::dvec3(coord(rng), coord(rng), coord(rng)));
    if (isFloat) {
      p = glm::dvec3(glm::vec3(p));
      n = glm::dvec3(glm::vec3(n));
    }
    for (int c = 0; c < 3; ++c) {
      row[at[c]] = p[c];
      row[at[3 + c]] = n[c];
    }
  }
  return f;
}

// Runs `vkrot rotate` with a rotation and translation on `in` (written to in.ply), to
// `outFormat`, and checks the output against the test's own encoding and decoding
// (support/ply_files.hpp): the header, comments and obj_info lines as the input's (but for the
// format line); every element, face and untouched property value for value, and byte for byte
// when the binary encoding is unchanged; positions within 9 eps |p| + 2 eps (|t| + |p'|) of
// R p + t and normals within 10 eps of R n, R p + t computed in long double.
void expectRotatedShape(const vkrot::test::PlyFile& in, const std::string& outFormat,
                        const std::string& out) {
  vkrot::test::PlyFile shape = in;
  shape.format = outFormat;
  shape.trailingSpace = false;
  const std::string header = vkrot::test::plyHeader(shape);
  ASSERT_EQ(out.substr(0, header.size()), header);
  const auto inRows = vkrot::test::plyRows(in, in.format, vkrot::test::plyBody(in));
  const auto outRows = vkrot::test::plyRows(in, outFormat, out.substr(header.size()));
  ASSERT_EQ(outRows.size(), inRows.size());
  const auto at = pointColumns(in.elements[0]);
  const double s = std::sin(20 * kDeg), n = std::sqrt(14.0);
  const auto q = vkrot::ref::quatFromWxyz(std::cos(20 * kDeg), s / n, 2 * s / n, 3 * s / n);
  const glm::dvec3 t(1.5, -2, 30);
  for (std::size_t e = 0; e < inRows.size(); ++e) {
    ASSERT_EQ(outRows[e].size(), inRows[e].size()) << in.elements[e].name;
    for (std::size_t r = 0; r < inRows[e].size(); ++r) {
      const auto& want = inRows[e][r];
      const auto& got = outRows[e][r];
      ASSERT_EQ(got.size(), want.size());
      for (std::size_t k = 0; k < want.size(); ++k) {
        const bool moved = e == 0 && std::find(at.begin(), at.end(), k) != at.end();
        if (!moved) {
          EXPECT_EQ(got[k], want[k]) << in.elements[e].name << " " << r << " value " << k;
        }
      }
      if (e != 0) continue;
      const glm::dvec3 p(want[at[0]], want[at[1]], want[at[2]]);
      const glm::dvec3 nrm(want[at[3]], want[at[4]], want[at[5]]);
      const glm::dvec3 exact = vkrot::test::rigidExact(q, t, p);
      const glm::dvec3 exactNormal = vkrot::test::rigidExact(q, glm::dvec3(0.0), nrm);
      const double bound = 9 * FLT_EPSILON * glm::length(p) +
                           2 * FLT_EPSILON * (glm::length(t) + glm::length(exact));
      EXPECT_LE(glm::length(glm::dvec3(got[at[0]], got[at[1]], got[at[2]]) - exact), bound)
          << "vertex " << r;
      EXPECT_LE(glm::length(glm::dvec3(got[at[3]], got[at[4]], got[at[5]]) - exactNormal),
                10 * FLT_EPSILON * glm::length(nrm))
          << "normal " << r;
    }
  }
  if (outFormat == in.format && outFormat != "ascii") {
    // Byte for byte: the input with only its positions and normals replaced by the output's.
    vkrot::test::PlyFile expected = in;
    for (std::size_t r = 0; r < expected.elements[0].rows.size(); ++r) {
      for (const std::size_t k : at) expected.elements[0].rows[r][k] = outRows[0][r][k];
    }
    EXPECT_EQ(out, vkrot::test::plyText(expected));
  }
}

TEST_P(cliWriterShape, KeepsEverythingButThePointsAndRotatesThose) {
  const WriterShape& c = GetParam();
  const vkrot::test::PlyFile in = scattered(c.make(), 41);
  file("in.ply", vkrot::test::plyText(in));
  const std::vector<std::string> transform = {"rotate", "--axis-angle-deg", "1,2,3,40",
                                              "--translate", "1.5,-2,30", "in.ply"};
  for (const std::string& format : {in.format, std::string(c.convertTo)}) {
    SCOPED_TRACE(in.format + " -> " + format);
    std::vector<std::string> args = transform;
    args.insert(args.end(), {"-o", "out.ply"});
    if (format != in.format) args.insert(args.end(), {"--format", format});
    const auto r = run(args);
    ASSERT_EQ(r.code, 0) << r.err;
    expectRotatedShape(in, format, contents("out.ply"));
  }
}

INSTANTIATE_TEST_SUITE_P(
    cli, cliWriterShape,
    ::testing::Values(
        WriterShape{"Blender", vkrot::test::blenderMesh, "ascii"},
        WriterShape{"MeshLabVcg", vkrot::test::meshlabVcgMesh, "binary_big_endian"},
        WriterShape{"PclBinary", [] { return vkrot::test::pclPointNormal("binary_little_endian"); },
                    "binary_big_endian"},
        WriterShape{"PclAscii", [] { return vkrot::test::pclPointNormal("ascii"); },
                    "binary_little_endian"},
        WriterShape{"Open3d", vkrot::test::open3dPointCloud, "ascii"},
        WriterShape{"CloudCompare", vkrot::test::cloudCompareCloud, "binary_little_endian"}));

// ---- help

using cliHelp = Cli;

TEST_F(cliHelp, ToolHelpListsCommandsOrderAndExitCodes) {
  const auto r = run({"--help"});
  ASSERT_EQ(r.code, 0);
  for (const char* s :
       {"devices", "rotate", "slerp", "--help", "--version", "w,x,y,z", "x,y,z,w", "VKROT_DEVICE",
        "Exit codes", "  2  usage", "  3  malformed", "  4  no usable Vulkan device"}) {
    EXPECT_THAT(r.out, HasSubstr(s));
  }
}

TEST_F(cliHelp, EveryCommandDocumentsEveryFlag) {
  const std::map<std::string, std::vector<const char*>> flags = {
      {"rotate",
       {"--quat-wxyz", "--quat-xyzw", "--axis-angle-deg", "--axis-angle-rad", "--check",
        "-v,--verbose,--stats", "-o,--output", "--device", "--backend", "--help", "x y z", "'#'",
        "Exit codes", "W,X,Y,Z", "X,Y,Z,W", "FIRST", "LAST", "Written as PLY", "$TMPDIR"}},
      {"slerp",
       {"--from-wxyz", "--from-xyzw", "--to-wxyz", "--to-xyzw", "--t", "--direct", "--xyzw",
        "--check", "-v,--verbose,--stats", "-o,--output", "--device", "--backend", "--help",
        "w0 x0 y0 z0 w1 x1 y1 z1 t", "'w x y z'", "Exit codes"}},
      {"devices", {"--device", "--backend", "--help", "Exit codes"}},
  };
  for (const auto& [command, names] : flags) {
    const auto r = run({command, "--help"});
    ASSERT_EQ(r.code, 0) << command;
    for (const char* name : names) EXPECT_THAT(r.out, HasSubstr(name)) << command;
  }
}

}  // namespace
