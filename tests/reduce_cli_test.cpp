// `vkrot mean` and `vkrot align` run as programs on every backend: known answers (a weighted mean
// worked out by hand, a rigid transform recovered from a transformed copy, --apply writing B
// onto A), and bad input (exit 3, a message naming the place, nothing on stdout, no output file).
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <gtest/gtest.h>

#include "support/cli_run.hpp"
#include "vkrot/reference.hpp"

namespace {

namespace fs = std::filesystem;

using Result = vkrot::test::CliResult;
using vkrot::test::readFile;

class ReduceCli : public ::testing::TestWithParam<const char*> {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("vkrot-reduce-cli-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Runs `vkrot ARGS --backend <param>` in the test's directory with `input` on stdin.
  Result run(const std::string& args, const std::string& input = {}) {
    return vkrot::test::runCliWithInput(dir_, args + " --backend " + GetParam(), input);
  }

  fs::path dir_;
};
INSTANTIATE_TEST_SUITE_P(Backends, ReduceCli, ::testing::Values("cpu", "cpu-fast", "vulkan"));

std::vector<double> numbers(const std::string& text) {
  std::string t = text;
  for (char& c : t) {
    if (c == ',') c = ' ';
  }
  std::istringstream in(t);
  std::vector<double> v;
  double x;
  while (in >> x) v.push_back(x);
  return v;
}

TEST_P(ReduceCli, WeightedMeanOfTwoRotations) {
  // The identity with weight 1 and 90 degrees about z with weight 3: in the (w, z) plane
  // M = [[2.5, 1.5], [1.5, 1.5]], whose dominant eigenvector is (1, (sqrt(10) - 1) / 3) normalised.
  const Result r = run("mean", "# w x y z weight\n1 0 0 0 1\n0.70710678 0 0 0.70710678 3\n");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::vector<double> q = numbers(r.out);
  ASSERT_EQ(q.size(), 4u) << r.out;
  const double z = (std::sqrt(10.0) - 1.0) / 3.0;
  const double n = std::sqrt(1.0 + z * z);
  EXPECT_NEAR(q[0], 1.0 / n, 1e-6);
  EXPECT_NEAR(q[1], 0.0, 1e-6);
  EXPECT_NEAR(q[2], 0.0, 1e-6);
  EXPECT_NEAR(q[3], z / n, 1e-6);
}

TEST_P(ReduceCli, MeanInXyzwOrderIgnoresTheSign) {
  // q and -q are the same rotation: the mean of 30 degrees about x given both ways is itself.
  const double s = std::sin(M_PI / 12), c = std::cos(M_PI / 12);
  std::ostringstream in;
  in.precision(17);
  in << s << " 0 0 " << c << "\n" << -s << " 0 0 " << -c << "\n";
  const Result r = run("mean --order xyzw", in.str());
  ASSERT_EQ(r.code, 0) << r.err;
  const std::vector<double> q = numbers(r.out);
  ASSERT_EQ(q.size(), 4u) << r.out;
  EXPECT_NEAR(q[0], s, 1e-6);
  EXPECT_NEAR(q[3], c, 1e-6);
}

TEST_P(ReduceCli, MeanRejectsBadLinesWithNothingOnStdout) {
  Result r = run("mean", "1 0 0 0\n1 0 zero 0\n");
  EXPECT_EQ(r.code, 3);
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_NE(r.err.find(":2"), std::string::npos) << r.err;
  r = run("mean", "1 0 0 0 -2\n");
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

TEST_P(ReduceCli, AlignRecoversARigidTransformAndApplies) {
  // B = R A + t for a known R, t: `align A B` prints the 4x4 matrix mapping B onto A, i.e.
  // [R^T | -R^T t], then an RMS residual near 0; --apply writes B mapped onto A.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-10.0, 10.0);
  const glm::dquat q = glm::normalize(vkrot::ref::quatFromWxyz(0.9, 0.1, -0.3, 0.2));
  const glm::dvec3 t(100.0, 200.0, -50.0);
  std::ofstream fa(dir_ / "A.xyz"), fb(dir_ / "B.xyz");
  fa.precision(17);
  fb.precision(17);
  std::vector<glm::dvec3> a;
  for (int i = 0; i < 500; ++i) {
    a.emplace_back(u(rng), u(rng), u(rng));
    const glm::dvec3 b = vkrot::ref::rotate(q, a.back()) + t;
    fa << a.back().x << " " << a.back().y << " " << a.back().z << "\n";
    fb << b.x << " " << b.y << " " << b.z << "\n";
  }
  fa.close();
  fb.close();
  Result r = run("align A.xyz B.xyz --apply BA.xyz");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::vector<double> v = numbers(r.out);
  ASSERT_EQ(v.size(), 17u) << r.out;
  const glm::dmat3 rt = glm::transpose(vkrot::ref::toMatrix(q));  // glm: column-major
  const glm::dvec3 tt = -(rt * t);
  for (int row = 0; row < 3; ++row) {
    for (int col = 0; col < 3; ++col) EXPECT_NEAR(v[row * 4 + col], rt[col][row], 2e-6) << row << col;
    EXPECT_NEAR(v[row * 4 + 3], tt[row], 1e-3) << row;
  }
  EXPECT_EQ(v[12], 0.0);
  EXPECT_EQ(v[15], 1.0);
  EXPECT_LT(v[16], 1e-4);  // RMS residual, metres
  const std::vector<double> applied = numbers(readFile(dir_ / "BA.xyz"));
  ASSERT_EQ(applied.size(), 3 * a.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_LT(glm::length(glm::dvec3(applied[3 * i], applied[3 * i + 1], applied[3 * i + 2]) - a[i]), 1e-3) << i;
  }
}

TEST_P(ReduceCli, AlignRefusesSetsThatDoNotPair) {
  std::ofstream(dir_ / "A.xyz") << "0 0 0\n1 0 0\n0 1 0\n";
  std::ofstream(dir_ / "B.xyz") << "0 0 0\n1 0 0\n";
  Result r = run("align A.xyz B.xyz --apply out.xyz");
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_FALSE(fs::exists(dir_ / "out.xyz"));
  std::ofstream(dir_ / "B.xyz") << "0 0 0\n1 0 0\n0 1 nan\n";
  r = run("align A.xyz B.xyz");
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_NE(r.err.find("B.xyz"), std::string::npos) << r.err;
}

}  // namespace
