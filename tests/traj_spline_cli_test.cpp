// `vkrot interpolate --spline` / `--squad` run as a program: TUM keyframes in, TUM lines out,
// the rotations checked against the long-double spline oracle (tests/support/spline_oracle.hpp)
// and, for squad, against the keyframes at their times; --spline with --squad is refused.

#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "support/cli_run.hpp"
#include "support/double_reference.hpp"
#include "support/spline_oracle.hpp"
#include "support/temp_dir.hpp"
#include "vkrot/reference.hpp"

namespace {

using vkrot::test::TempDir;
using vkrot::test::writeFile;

using Result = vkrot::test::CliResult;

Result run(const TempDir& dir, const std::string& args) { return vkrot::test::runCli(dir.dir(), args); }

const char* kTum =
    "# timestamp tx ty tz qx qy qz qw\n"
    "100.0 0 0 0 0 0 0 1\n"
    "100.5 1 0 0 0 0 0.70710678118654752 0.70710678118654752\n"
    "101.5 1 2 0 0.5 0.5 0.5 0.5\n"
    "102.0 0 2 0 0 0.6 0 0.8\n";

const std::vector<double> kTimes{100.0, 100.5, 101.5, 102.0};
std::vector<glm::dquat> keyRotations() {
  return {vkrot::ref::quatFromXyzw(0.0, 0.0, 0.0, 1.0),
          vkrot::ref::quatFromXyzw(0.0, 0.0, 0.70710678118654752, 0.70710678118654752),
          vkrot::ref::quatFromXyzw(0.5, 0.5, 0.5, 0.5), vkrot::ref::quatFromXyzw(0.0, 0.6, 0.0, 0.8)};
}

struct Line {
  double t, x, y, z;
  glm::dquat q;
};
std::vector<Line> parse(const std::string& out) {
  std::istringstream lines(out);
  std::vector<Line> r;
  Line l;
  while (lines >> l.t >> l.x >> l.y >> l.z >> l.q.x >> l.q.y >> l.q.z >> l.q.w) r.push_back(l);
  return r;
}

TEST(InterpolateSplineCli, SplineAgainstTheOracle) {
  TempDir dir;
  writeFile((dir.dir() / "k.tum").string(), kTum);
  const vkrot::test::SplineOracle oracle(kTimes, keyRotations());
  for (const char* backend : {"cpu", "cpu-fast", "vulkan"}) {
    const Result r = run(dir, std::string("interpolate --spline --backend ") + backend + " --keyframes '" +
                                  (dir.dir() / "k.tum").string() + "' --times 100.25,100.5,101,101.75,102");
    ASSERT_EQ(r.code, 0) << backend << ": " << r.err;
    const std::vector<Line> lines = parse(r.out);
    ASSERT_EQ(lines.size(), 5u) << backend << ": " << r.out;
    for (const Line& l : lines) {
      // Offsets from the first pose are float (2 s: 1.2e-7 s); the spline's bound 2e-6 rad.
      EXPECT_LE(vkrot::test::rotationAngleBetween(l.q, oracle.at((long double)l.t).rotation), 3e-6)
          << backend << " t = " << l.t;
    }
    EXPECT_NEAR(lines[1].x, 1.0, 1e-9);  // the translation stays linear: the pose at 100.5
    EXPECT_NEAR(lines[2].y, 1.0, 1e-9);
  }
}

TEST(InterpolateSplineCli, SquadThroughTheKeyframes) {
  TempDir dir;
  writeFile((dir.dir() / "k.tum").string(), kTum);
  const Result r = run(dir, "interpolate --squad --backend cpu --keyframes '" + (dir.dir() / "k.tum").string() +
                                "' --times 100,100.5,101.5,102");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::vector<Line> lines = parse(r.out);
  ASSERT_EQ(lines.size(), 4u) << r.out;
  const std::vector<glm::dquat> kq = keyRotations();
  for (std::size_t i = 0; i < 4; ++i) EXPECT_LE(vkrot::test::rotationAngleBetween(lines[i].q, kq[i]), 2e-6) << i;
}

TEST(InterpolateSplineCli, OutsideAndConflictingFlags) {
  TempDir dir;
  const std::string k = (dir.dir() / "k.tum").string();
  writeFile(k, kTum);
  Result r = run(dir, "interpolate --spline --backend cpu --keyframes '" + k + "' --times 99");
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("time 1"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());
  r = run(dir, "interpolate --spline --clamp --backend cpu --keyframes '" + k + "' --times 99");
  EXPECT_EQ(r.code, 0) << r.err;
  ASSERT_EQ(parse(r.out).size(), 1u);
  EXPECT_LE(vkrot::test::rotationAngleBetween(parse(r.out)[0].q, keyRotations()[0]), 2e-6);
  r = run(dir, "interpolate --spline --squad --backend cpu --keyframes '" + k + "' --times 100");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("--squad"), std::string::npos) << r.err;
}

}  // namespace
