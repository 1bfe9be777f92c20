// vkrot/double_points.hpp: double points far from the origin through the float32 kernels,
// against the long-double oracle (support/double_reference.hpp), on the CPU reference and the
// CPU fast path (no Vulkan device needed; the Python tests run the same path on Vulkan).
//
// Bound (double_points.hpp): |p' - exact| <= (8 + 1/2) eps |p - o| + 8 DBL_EPSILON (|o| + |t| +
// |p'|) with |p - o| <= |p| / 2 and the run's offset o; o is internal, so the tests use
// |p - o| <= min(|p| / 2, h) with h the data's known half-diagonal, and |o| <= 1.5 |p|.
#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <random>
#include <vector>

#include "support/double_reference.hpp"
#include "vkrot/bounds.hpp"
#include "vkrot/double_points.hpp"
#include "vkrot/engine.hpp"
#include "vkrot/pose.hpp"

namespace vkrot {
namespace {

constexpr double kEps = bounds::kEps;

double bound(const glm::dvec3& p, double halfExtent, const glm::dvec3& t, const glm::dvec3& out,
             double rotationEps = bounds::kRotateEps + 0.5) {
  const double pn = glm::length(p);
  return rotationEps * kEps * std::min(0.5 * pn, halfExtent) +
         8 * DBL_EPSILON * (1.5 * pn + glm::length(t) + glm::length(out)) + 1e-300;
}

// A cluster of n points, half-extent `radius` per axis, around `centre`.
std::vector<glm::dvec3> cluster(std::size_t n, const glm::dvec3& centre, double radius,
                                unsigned seed) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(-radius, radius);
  std::vector<glm::dvec3> p(n);
  for (auto& v : p) v = centre + glm::dvec3(u(gen), u(gen), u(gen));
  return p;
}

EngineOptions optionsFor(Backend b) {
  EngineOptions o;
  o.backend = b;
  return o;
}

class DoublePoints : public ::testing::TestWithParam<Backend> {
 protected:
  Engine engine{optionsFor(GetParam())};
};

TEST_P(DoublePoints, RigidFarFromOriginWithinBound) {
  const glm::dvec3 centre(4.1e6, -3.7e6, 512.25);
  const double radius = 25;  // half-diagonal sqrt(3) * 25
  const auto in = cluster(3000, centre, radius, 1);
  const Pose pose = Pose::fromRotation(glm::normalize(glm::dquat(0.9, 0.1, -0.3, 0.2)),
                                       glm::dvec3(12.5, -1e3, 3.0));
  std::vector<glm::dvec3> out(in.size());
  transformDoublePoints(engine, pose, in, out);
  double worst = 0;
  for (std::size_t i = 0; i < in.size(); ++i) {
    const glm::dvec3 exact = test::rigidExact(pose.rotation, pose.translation, in[i]);
    const double err = glm::length(out[i] - exact);
    const double b = bound(in[i], std::sqrt(3.0) * radius, pose.translation, exact);
    ASSERT_LE(err, b) << "point " << i;
    worst = std::max(worst, err);
  }
  // Sub-millimetre at 4e6 m: a float32 transform of the raw coordinates errs by ~0.5 m.
  EXPECT_LT(worst, 1e-4);
}

TEST_P(DoublePoints, MixedMagnitudesCutIntoRuns) {
  // Far points with near ones and an outlier between them: each point within its own bound.
  std::vector<glm::dvec3> in = cluster(600, glm::dvec3(4e6, 4e6, 0), 10, 2);
  const auto near = cluster(300, glm::dvec3(0.0), 2, 3);
  in.insert(in.begin() + 200, near.begin(), near.end());
  in.insert(in.begin() + 450, glm::dvec3(1e12, -3, 7));
  in.insert(in.begin() + 10, glm::dvec3(0.0));
  const Pose pose = Pose::fromRotation(glm::normalize(glm::dquat(0.3, -0.5, 0.7, 0.1)));
  std::vector<glm::dvec3> out(in.size());
  transformDoublePoints(engine, pose, in, out);
  for (std::size_t i = 0; i < in.size(); ++i) {
    const glm::dvec3 exact = test::rigidExact(pose.rotation, glm::dvec3(0.0), in[i]);
    ASSERT_LE(glm::length(out[i] - exact), bound(in[i], 1e300, glm::dvec3(0.0), exact))
        << "point " << i;
  }
}

TEST_P(DoublePoints, PerPointQuaternions) {
  const auto in = cluster(2000, glm::dvec3(-3.9e6, 2e5, 4.2e6), 30, 4);
  std::mt19937 gen(5);
  std::normal_distribution<float> n;
  std::vector<glm::quat> q(in.size());
  for (auto& v : q) v = ref::quatFromXyzw(n(gen), n(gen), n(gen), n(gen));
  std::vector<glm::dvec3> out(in.size());
  rotateDoublePoints(engine, q, in, out);
  for (std::size_t i = 0; i < in.size(); ++i) {
    const glm::dvec3 exact = test::rigidExact(glm::dquat(q[i]), glm::dvec3(0.0), in[i]);
    ASSERT_LE(glm::length(out[i] - exact),
              bound(in[i], std::sqrt(3.0) * 30, glm::dvec3(0.0), exact))
        << "point " << i;
  }
}

TEST_P(DoublePoints, DeskewFarFromOrigin) {
  const auto in = cluster(2000, glm::dvec3(4e6, 1e6, 30), 20, 6);
  const Pose start = Pose::fromRotation(glm::normalize(glm::dquat(1, 0.02, 0.0, 0.1)),
                                        glm::dvec3(10, 0, 0));
  const Pose end = Pose::fromRotation(glm::normalize(glm::dquat(1, -0.05, 0.03, 0.25)),
                                      glm::dvec3(12, 1.5, -0.2));
  std::vector<float> tau(in.size());
  for (std::size_t i = 0; i < tau.size(); ++i) tau[i] = -0.5f + 2.0f * float(i) / float(tau.size());
  std::vector<glm::dvec3> out(in.size());
  transformInterpolatedDoublePoints(engine, start, end, tau, in, out);
  for (std::size_t i = 0; i < in.size(); ++i) {
    const glm::dvec3 exact = test::interpolatedExact(start.rotation, start.translation,
                                                     end.rotation, end.translation, tau[i], in[i]);
    // The device's part is the rotate-only de-skew bound on r = p - o.
    const double rotationEps = bounds::kDeskewRotation / kEps + bounds::kRotateEps + 0.5;
    ASSERT_LE(glm::length(out[i] - exact),
              bound(in[i], std::sqrt(3.0) * 20, end.translation, exact, rotationEps) +
                  8 * DBL_EPSILON * glm::length(start.translation))
        << "point " << i;
  }
}

TEST_P(DoublePoints, InPlaceIsTheSameAsOutOfPlace) {
  auto in = cluster(1000, glm::dvec3(4e6, 0, 0), 5, 7);
  const Pose pose = Pose::fromRotation(glm::normalize(glm::dquat(0.5, 0.5, 0.5, -0.5)),
                                       glm::dvec3(1, 2, 3));
  std::vector<glm::dvec3> out(in.size());
  transformDoublePoints(engine, pose, in, out);
  transformDoublePoints(engine, pose, in, in);
  EXPECT_EQ(in, out);
}

TEST_P(DoublePoints, RejectsBadArguments) {
  std::vector<glm::dvec3> p(10, glm::dvec3(1.0)), out(9);
  const Pose pose = Pose::identity();
  EXPECT_THROW(transformDoublePoints(engine, pose, p, out), Error);
  // Partial overlap.
  EXPECT_THROW(transformDoublePoints(engine, pose, std::span<const glm::dvec3>(p).subspan(0, 9),
                                     std::span<glm::dvec3>(p).subspan(1, 9)),
               Error);
  std::vector<glm::quat> q(3, ref::quatFromXyzw(0.f, 0.f, 0.f, 1.f));
  std::vector<glm::dvec3> same(10);
  EXPECT_THROW(rotateDoublePoints(engine, q, p, same), Error);
  std::vector<float> tau(4);
  EXPECT_THROW(transformInterpolatedDoublePoints(engine, pose, pose, tau, p, same), Error);
  Pose zero = pose;
  zero.rotation = glm::dquat(0, 0, 0, 0);
  try {
    transformDoublePoints(engine, zero, p, same);
    FAIL() << "a zero rotation was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::InvalidArgument);
  }
}

INSTANTIATE_TEST_SUITE_P(Backends, DoublePoints,
                         ::testing::Values(Backend::Cpu, Backend::CpuFast),
                         [](const auto& info) {
                           return info.param == Backend::Cpu ? std::string("Cpu")
                                                             : std::string("CpuFast");
                         });

}  // namespace
}  // namespace vkrot
