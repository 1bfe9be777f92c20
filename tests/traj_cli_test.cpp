// `vkrot interpolate` run as a program: TUM keyframes in, TUM lines out (checked against the
// long-double oracle), bad input is exit 3 naming line and column, a time outside the
// trajectory is exit 3 naming it, --clamp clamps.

#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "support/cli_run.hpp"
#include "support/double_reference.hpp"
#include "support/temp_dir.hpp"
#include "support/trajectory_oracle.hpp"
#include "vkrot/reference.hpp"

namespace {

using vkrot::test::TempDir;
using vkrot::test::writeFile;

using Result = vkrot::test::CliResult;

Result run(const TempDir& dir, const std::string& args) { return vkrot::test::runCli(dir.dir(), args); }

const char* kTum =
    "# timestamp tx ty tz qx qy qz qw\n"
    "1700000000.0 0 0 0 0 0 0 1\n"
    "1700000000.1 1 0 0 0 0 0.70710678118654752 0.70710678118654752\n"
    "1700000000.3 1 2 0 0.5 0.5 0.5 0.5\n";

TEST(InterpolateCli, PrintsTumLinesAgainstTheOracle) {
  TempDir dir;
  writeFile((dir.dir() / "k.tum").string(), kTum);
  for (const char* backend : {"cpu", "cpu-fast", "vulkan"}) {
    const Result r = run(dir, std::string("interpolate --backend ") + backend + " --keyframes '" +
                                  (dir.dir() / "k.tum").string() + "' --times 1700000000.05,1700000000.2,1700000000.3");
    ASSERT_EQ(r.code, 0) << backend << ": " << r.err;
    const std::vector<double> kt{1700000000.0, 1700000000.1, 1700000000.3};
    const std::vector<glm::dquat> kq{vkrot::ref::quatFromXyzw(0.0, 0.0, 0.0, 1.0),
                                     vkrot::ref::quatFromXyzw(0.0, 0.0, 0.70710678118654752, 0.70710678118654752),
                                     vkrot::ref::quatFromXyzw(0.5, 0.5, 0.5, 0.5)};
    std::istringstream lines(r.out);
    const double expectT[3][3] = {{0.5, 0, 0}, {1, 1, 0}, {1, 2, 0}};
    for (int i = 0; i < 3; ++i) {
      double t, x, y, z;
      glm::dquat q;
      ASSERT_TRUE(lines >> t >> x >> y >> z >> q.x >> q.y >> q.z >> q.w) << backend << ": " << r.out;
      // A Unix time in double resolves 2.4e-7 s: over gaps of 0.1-0.2 s, 2.4e-6 of the step.
      EXPECT_NEAR(x, expectT[i][0], 1e-5);
      EXPECT_NEAR(y, expectT[i][1], 1e-5);
      EXPECT_NEAR(z, expectT[i][2], 1e-5);
      const glm::dquat exact = vkrot::test::keyframeSlerpExact(kt, kq, (long double)t);
      // Query offsets are float relative to the first pose (0.3 s: 1.5e-8 s), the slerp 8e-7 rad.
      EXPECT_LE(vkrot::test::rotationAngleBetween(q, exact), 2e-6) << backend << " line " << i;
    }
  }
}

TEST(InterpolateCli, BadInputIsExit3NamingLineAndColumn) {
  TempDir dir;
  const std::string k = (dir.dir() / "k.tum").string();
  writeFile(k, "0 0 0 0 0 0 0 1\n1 0 0 0 0 0 x 1\n");
  Result r = run(dir, "interpolate --backend cpu --keyframes '" + k + "' --times 0.5");
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("k.tum:2:13"), std::string::npos) << r.err;
  EXPECT_EQ(r.out, "");
  writeFile(k, "0 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1\n");
  r = run(dir, "interpolate --backend cpu --keyframes '" + k + "' --times 0.5,2");
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("--times: time 2"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("outside the trajectory"), std::string::npos) << r.err;
  EXPECT_EQ(r.out, "");
  r = run(dir, "interpolate --backend cpu --clamp --keyframes '" + k + "' --times 0.5,2");
  EXPECT_EQ(r.code, 0) << r.err;
  writeFile(k, "0 0 0 0 0 0 0 1\n0 0 0 0 0 0 0 1\n");
  r = run(dir, "interpolate --backend cpu --keyframes '" + k + "' --times 0");
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("k.tum:2:1"), std::string::npos) << r.err;
}

}  // namespace
