// The mean rotation (Engine::meanRotation: reduce_mean.comp, the CpuFast sums, the reference) on
// every backend against the long-double oracle (tests/support/reduce_oracle.hpp) and known answers.
#include <cmath>
#include <cstdio>
#include <random>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "support/gpu_environment.hpp"
#include "support/reduce_oracle.hpp"
#include "vkrot/engine.hpp"

namespace vkrot::test {
namespace {

constexpr long double kEps = 0x1p-24L;

class MeanRotationTest : public BackendTest {};

INSTANTIATE_TEST_SUITE_P(Backends, MeanRotationTest,
                         ::testing::Values(Backend::Vulkan, Backend::CpuFast, Backend::Cpu), backendName);

glm::quat randomUnit(std::mt19937& rng) {
  std::normal_distribution<float> g;
  glm::quat q = ref::quatFromXyzw(g(rng), g(rng), g(rng), g(rng));
  return glm::normalize(q);
}

// q = r exp(angle up to maxAngle about a random axis), with a random sign and scale.
glm::quat perturbed(std::mt19937& rng, const glm::dquat& r, double maxAngle, bool conjugatePair, glm::dquat* p) {
  std::normal_distribution<double> g;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  glm::dvec3 axis = glm::normalize(glm::dvec3(g(rng), g(rng), g(rng)));
  const double angle = maxAngle * u(rng);
  *p = ref::quatFromWxyz(std::cos(angle / 2), std::sin(angle / 2) * axis.x, std::sin(angle / 2) * axis.y,
                         std::sin(angle / 2) * axis.z);
  (void)conjugatePair;
  const glm::dquat q = r * *p;
  return glm::quat(q);
}

// Davis-Kahan with every entry of M within 6 eps sum w: the rotation angle error.
// 2 ||dM|| / gap (Davis-Kahan), ||dM|| <= 4 x the entry bound 13 eps sum w (vkrot/alignment.hpp).
long double meanBound(const MeanOracle& o) { return 104 * kEps * o.weightSum / (o.lambda(3) - o.lambda(2)); }

TEST_P(MeanRotationTest, WeightedClusterMatchesTheOracle) {
  std::mt19937 rng(11);
  const std::size_t n = GetParam() == Backend::Cpu ? 300000 : 1000000;
  const glm::dquat r = glm::dquat(randomUnit(rng));
  std::vector<glm::quat> q(n);
  std::vector<float> w(n);
  std::uniform_real_distribution<float> uw(0.0f, 2.0f), us(0.5f, 3.0f);
  glm::dquat p;
  for (std::size_t i = 0; i < n; ++i) {
    q[i] = perturbed(rng, r, 1.0, false, &p) * (i % 2 ? -us(rng) : us(rng));
    w[i] = uw(rng);
  }
  const MeanOracle o = meanOracle(q, w);
  const MeanRotation m = engine().meanRotation(q, w);
  const long double err = rotationAngle(toL(m.rotation), o.q);
  const long double bound = meanBound(o);
  std::printf("meanRotation %s n=%zu: angle error %.3Lg rad (bound %.3Lg)\n", toString(GetParam()), n, err, bound);
  EXPECT_LE(err, bound);
  EXPECT_NEAR(m.weightSum, static_cast<double>(o.weightSum), 1e-6 * static_cast<double>(o.weightSum));
  EXPECT_NEAR(m.eigenvalues[3], static_cast<double>(o.lambda(3) / o.weightSum), 1e-5);
  EXPECT_NEAR(glm::length(m.rotation), 1.0, 1e-12);
  EXPECT_GE(m.rotation.w, 0.0);
  // Unweighted, and the async twin.
  const MeanOracle o1 = meanOracle(q, {});
  MeanRotation m1;
  engine().meanRotationAsync(q, {}, m1).wait();
  EXPECT_LE(rotationAngle(toL(m1.rotation), o1.q), meanBound(o1));
}

TEST_P(MeanRotationTest, SymmetricPairsGiveTheCentre) {
  // {r p, r p^-1}: M = L(r) diag(2 v v^T, 2 w^2) L(r)^T, whose dominant eigenvector is r.
  std::mt19937 rng(12);
  const std::size_t n = 200000;
  const glm::dquat r = glm::dquat(randomUnit(rng));
  std::vector<glm::quat> q;
  glm::dquat p;
  for (std::size_t i = 0; i < n / 2; ++i) {
    (void)perturbed(rng, r, 1.2, true, &p);
    q.push_back(glm::quat(r * p));
    q.push_back(glm::quat(r * glm::conjugate(p)));
  }
  const MeanOracle o = meanOracle(q, {});
  const MeanRotation m = engine().meanRotation(q);
  const long double err = rotationAngle(toL(m.rotation), toL(r));
  std::printf("meanRotation %s symmetric pairs: angle error to r %.3Lg rad\n", toString(GetParam()), err);
  EXPECT_LE(err, meanBound(o) + 8 * kEps);
}

TEST_P(MeanRotationTest, EqualRotationsAndEverySizeOfTail) {
  std::mt19937 rng(13);
  for (std::size_t n : {1u, 2u, 63u, 64u, 65u, 129u, 16383u, 16384u, 16385u, 40000u}) {
    const glm::quat r = randomUnit(rng);
    std::vector<glm::quat> q(n);
    std::uniform_real_distribution<float> us(0.1f, 10.0f);
    for (std::size_t i = 0; i < n; ++i) q[i] = r * (i % 3 == 0 ? -us(rng) : us(rng));
    const MeanRotation m = engine().meanRotation(q);
    const glm::dquat rd(r);
    EXPECT_LE(rotationAngle(toL(m.rotation), toL(rd / glm::length(rd))), 1e-6L) << n;
    EXPECT_NEAR(m.eigenvalues[3], 1.0, 1e-6) << n;
  }
}

TEST_P(MeanRotationTest, BadInputNamesTheElement) {
  const glm::quat one = ref::quatFromWxyz(1.0f, 0.0f, 0.0f, 0.0f);
  std::vector<glm::quat> q(1000, one);
  std::vector<float> w(1000, 1.0f);
  auto message = [&](std::span<const glm::quat> qs, std::span<const float> ws) -> std::string {
    try {
      (void)engine().meanRotation(qs, ws);
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), Error::Kind::InvalidArgument);
      return e.what();
    }
    return "no error";
  };
  q[700] = ref::quatFromWxyz(0.0f, 0.0f, 0.0f, 0.0f);
  EXPECT_NE(message(q, w).find("quaternion 700 is zero"), std::string::npos) << message(q, w);
  q[700] = one;
  q[999] = ref::quatFromWxyz(NAN, 0.0f, 0.0f, 0.0f);
  EXPECT_NE(message(q, w).find("quaternion 999"), std::string::npos);
  q[999] = one;
  w[5] = -1.0f;
  EXPECT_NE(message(q, w).find("weight 5 is negative"), std::string::npos);
  std::fill(w.begin(), w.end(), 0.0f);
  EXPECT_NE(message(q, w).find("sum to 0"), std::string::npos);
  EXPECT_NE(message(q, std::span<const float>(w).first(3)).find("3 weights for 1000"), std::string::npos);
  EXPECT_NE(message({}, {}).find("no quaternions"), std::string::npos);
  MeanRotation m;
  EXPECT_THROW(engine().meanRotationAsync({}, {}, m).wait(), Error);
}

// The bad record inside a whole block (CpuFast's blocks are 16384 records of SIMD lanes; the
// GPU's 64), at each lane position of a vector, named as in a short array.
TEST_P(MeanRotationTest, BadRecordInsideABlockIsNamed) {
  const std::size_t n = 3 * 16384 + 5;
  const glm::quat one = ref::quatFromWxyz(0.5f, 0.5f, 0.5f, 0.5f);
  std::vector<glm::quat> q(n, one);
  std::vector<float> w(n, 2.0f);
  for (std::size_t bad : {std::size_t{20000}, std::size_t{20001}, std::size_t{20003}, std::size_t{20007},
                          std::size_t{40015}, std::size_t{16384}}) {
    q[bad] = ref::quatFromWxyz(0.0f, 0.0f, NAN, 0.0f);
    try {
      (void)engine().meanRotation(q, w);
      ADD_FAILURE() << "no error for quaternion " << bad;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("quaternion " + std::to_string(bad) + " "), std::string::npos) << e.what();
    }
    q[bad] = one;
    w[bad] = std::numeric_limits<float>::infinity();
    try {
      (void)engine().meanRotation(q, w);
      ADD_FAILURE() << "no error for weight " << bad;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("weight " + std::to_string(bad) + " "), std::string::npos) << e.what();
    }
    w[bad] = 2.0f;
  }
  const MeanRotation m = engine().meanRotation(q, w);
  EXPECT_NEAR(m.weightSum, 2.0 * static_cast<double>(n), 1e-9 * static_cast<double>(n));
  EXPECT_LE(rotationAngle(toL(m.rotation), toL(glm::dquat(one))), 1e-6L);
}

}  // namespace
}  // namespace vkrot::test
