// `vkrot convert` run as a program: formats both ways on every backend, the gimbal-lock column,
// and bad input (line and column on stderr, exit 3, nothing on stdout).
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "support/cli_run.hpp"

namespace {

using Result = vkrot::test::CliResult;

// Runs `vkrot ARGS` with `input` on stdin.
Result run(const std::string& args, const std::string& input) {
  const vkrot::test::TempDir dir("vkrot-convert-cli");
  return vkrot::test::runCliWithInput(dir.dir(), args, input);
}

std::vector<std::vector<double>> rows(const std::string& text) {
  std::vector<std::vector<double>> out;
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    std::istringstream in(line);
    std::vector<double> r;
    double v;
    while (in >> v) r.push_back(v);
    out.push_back(r);
  }
  return out;
}

class ConvertCli : public ::testing::TestWithParam<const char*> {};
INSTANTIATE_TEST_SUITE_P(Backends, ConvertCli, ::testing::Values("cpu", "cpu-fast", "vulkan"));

TEST_P(ConvertCli, QuaternionToEulerDegreesAndBack) {
  const std::string backend = std::string(" --backend ") + GetParam();
  // 90 degrees about x; then yaw 30 about z
  Result r = run("convert --from quat-wxyz --to euler-deg:zyx" + backend,
                 "0.70710678 0.70710678 0 0\n# comment\n\n0.96592583 0 0 0.25881905\n");
  ASSERT_EQ(r.code, 0) << r.err;
  auto e = rows(r.out);
  ASSERT_EQ(e.size(), 2u);
  const std::vector<double> want[2] = {{0, 0, 90}, {30, 0, 0}};
  for (int i = 0; i < 2; ++i) {
    ASSERT_EQ(e[i].size(), 3u);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(e[i][k], want[i][k], 1e-4) << i << " " << k;
  }
  r = run("convert --from euler-deg:zyx --to quat-wxyz" + backend, "0 0 90\n30 0 0\n");
  ASSERT_EQ(r.code, 0) << r.err;
  e = rows(r.out);
  ASSERT_EQ(e.size(), 2u);
  EXPECT_NEAR(e[0][0], 0.70710678, 1e-6);
  EXPECT_NEAR(e[0][1], 0.70710678, 1e-6);
  EXPECT_NEAR(e[1][3], 0.25881905, 1e-6);
}

TEST_P(ConvertCli, MatrixRotVecAxisAngle) {
  const std::string backend = std::string(" --backend ") + GetParam();
  // 90 degrees about z, row-major
  Result r = run("convert --from matrix --to rotvec" + backend, "0 -1 0 1 0 0 0 0 1\n");
  ASSERT_EQ(r.code, 0) << r.err;
  auto v = rows(r.out);
  ASSERT_EQ(v.size(), 1u);
  ASSERT_EQ(v[0].size(), 3u);
  EXPECT_NEAR(v[0][2], M_PI / 2, 1e-6);
  EXPECT_NEAR(v[0][0], 0, 1e-7);
  r = run("convert --from rotvec --to axis-angle-deg" + backend, "0 0 1.5707963\n");
  ASSERT_EQ(r.code, 0) << r.err;
  v = rows(r.out);
  ASSERT_EQ(v[0].size(), 4u);
  EXPECT_NEAR(v[0][2], 1, 1e-6);
  EXPECT_NEAR(v[0][3], 90, 1e-4);
  r = run("convert --from axis-angle-deg --to matrix" + backend, "0 0 2 90\n");
  ASSERT_EQ(r.code, 0) << r.err;
  v = rows(r.out);
  ASSERT_EQ(v[0].size(), 9u);
  const double m[9] = {0, -1, 0, 1, 0, 0, 0, 0, 1};
  for (int k = 0; k < 9; ++k) EXPECT_NEAR(v[0][k], m[k], 1e-6) << k;
}

TEST(ConvertCli, GimbalFlagColumn) {
  // pitch 90 degrees (zyx): gimbal lock; and an ordinary rotation
  const Result r = run("convert --from euler-deg:zyx --to euler-deg:zyx --gimbal-flag --backend cpu",
                       "10 90 20\n10 20 30\n");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto e = rows(r.out);
  ASSERT_EQ(e.size(), 2u);
  ASSERT_EQ(e[0].size(), 4u);
  EXPECT_EQ(e[0][3], 1);
  EXPECT_EQ(e[0][2], 0);  // the third angle set to 0
  EXPECT_NEAR(e[0][0], -10, 1e-3);  // yaw - roll carries the rest
  EXPECT_EQ(e[1][3], 0);
}

TEST(ConvertCli, BadInputNamesLineAndColumn) {
  Result r = run("convert --from quat-wxyz --to matrix --backend cpu", "1 0 0 0\n1 0 x 0\n");
  EXPECT_EQ(r.code, 3);
  EXPECT_TRUE(r.out.empty());
  EXPECT_NE(r.err.find(":2:5"), std::string::npos) << r.err;
  r = run("convert --from quat-wxyz --to matrix --backend cpu", "1 0 0\n");
  EXPECT_EQ(r.code, 3);
  EXPECT_TRUE(r.out.empty());
  EXPECT_NE(r.err.find(":1"), std::string::npos) << r.err;
  r = run("convert --from quat-wxyz --to matrix --backend cpu", "1 0 0 0\n0 0 0 0\n");
  EXPECT_EQ(r.code, 3);
  EXPECT_TRUE(r.out.empty());
  EXPECT_NE(r.err.find(":2:1: the zero quaternion"), std::string::npos) << r.err;
  r = run("convert --from quaternion --to matrix", "");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--from"), std::string::npos) << r.err;
  r = run("convert --from euler-deg:zzy --to matrix", "");
  EXPECT_EQ(r.code, 2);
  r = run("convert --help", "");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("gimbal"), std::string::npos);
}

}  // namespace
