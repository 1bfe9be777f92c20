// transformInterpolatedDoublePoints along K keyframe poses (vkrot/double_points.hpp): double
// points far from the origin through the float32 de-skew kernel, on every backend, against the
// long-double oracle of the double poses (tests/support/trajectory_oracle.hpp), and ref::PoseTrack
// (the host's R(t) o + T(t) in double) against the same oracle.
//
// Bound per point (eps = FLT_EPSILON): the device rotates r = p - o by R(t) within
// (1.6e-6 + 8 eps) |r| (engine.hpp, the keyframe form), r rounded to float adds eps/2 |r|, with
// |r| <= min(|p| / 2, h) (h the cluster's half-diagonal); the host's part is a few DBL_EPSILON
// (|o| + |T| + |p'|).
#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "support/gpu_environment.hpp"
#include "support/trajectory_oracle.hpp"
#include "vkrot/double_points.hpp"
#include "vkrot/engine.hpp"
#include "vkrot/reference_trajectory.hpp"

namespace vkrot::test {
namespace {

constexpr double kEps = FLT_EPSILON;

struct Track {
  std::vector<double> times;
  std::vector<Pose> poses;
  std::vector<glm::dquat> rotations;
  std::vector<glm::dvec3> translations;
};

// K poses over [0, 0.1] s: rotation steps up to 0.08 rad, translations near `origin`.
Track sweep(std::mt19937_64& rng, std::size_t k, const glm::dvec3& origin) {
  std::uniform_real_distribution<double> u(-1, 1), gap(0.5, 1.5);
  Track tr;
  glm::dquat q = glm::normalize(ref::quatFromWxyz(0.8, -0.2, 0.4, 0.1));
  glm::dvec3 t = origin;
  double time = 0;
  for (std::size_t i = 0; i < k; ++i) {
    tr.times.push_back(time);
    tr.rotations.push_back(q);
    tr.translations.push_back(t);
    tr.poses.push_back(Pose::fromRotation(q, t));
    time += gap(rng) * 0.1 / double(k);
    q = glm::normalize(ref::fromAxisAngle<double>(glm::normalize(glm::dvec3(u(rng), u(rng), u(rng))),
                                                  0.08 * (0.5 + 0.5 * u(rng))) * q);
    t += glm::dvec3(u(rng), u(rng), u(rng)) * 0.2;
  }
  return tr;
}

class TrajectoryDoublePoints : public BackendTest {};

INSTANTIATE_TEST_SUITE_P(Backends, TrajectoryDoublePoints,
                         ::testing::Values(Backend::Vulkan, Backend::CpuFast, Backend::Cpu), backendName);

TEST_P(TrajectoryDoublePoints, FarFromTheOriginWithinTheBound) {
  std::mt19937_64 rng(31);
  const Track tr = sweep(rng, 24, glm::dvec3(4.1e6, -3.7e6, 512.25));
  const double radius = 20;
  std::uniform_real_distribution<double> u(-radius, radius), when(0, 0.1);
  const glm::dvec3 centre(4.1e6 + 30, -3.7e6 - 10, 500);
  std::vector<glm::dvec3> in(20000), out(in.size());
  std::vector<float> times(in.size());
  for (std::size_t i = 0; i < in.size(); ++i) {
    in[i] = centre + glm::dvec3(u(rng), u(rng), u(rng));
    times[i] = static_cast<float>(i < 2 ? tr.times[i == 0 ? 0 : tr.times.size() - 1] : when(rng));
  }
  // Float query times: point 1 at the last pose's time rounded to float, just beyond it: clamped
  // (the oracle clamps too).
  transformInterpolatedDoublePoints(engine(), tr.times, tr.poses, times, in, out, {OutOfRange::Clamp, 0.0});
  const double h = std::sqrt(3.0) * radius;
  double worst = 0, worstUse = 0;
  for (std::size_t i = 0; i < in.size(); ++i) {
    const glm::dvec3 exact = deskewKeyframesExact(tr.times, tr.rotations, tr.translations, times[i], in[i], false);
    const double e = glm::length(out[i] - exact);
    const double r = std::min(0.5 * glm::length(in[i]), h);
    const double bound = (1.6e-6 + 8.5 * kEps) * r +
                         8 * DBL_EPSILON * (1.5 * glm::length(in[i]) + glm::length(tr.translations[0]) + 1e3 +
                                            glm::length(exact));
    ASSERT_LE(e, bound) << "point " << i;
    worst = std::max(worst, e);
    worstUse = std::max(worstUse, e / bound);
  }
  std::printf("[ measured ] %s: 24 poses at 5.5e6 m, %zu points: max error %.3g m, %.3g of the bound\n",
              toString(GetParam()), in.size(), worst, worstUse);
  // A float32 de-skew of the raw coordinates errs by metres here.
  EXPECT_LT(worst, 1e-4);
}

TEST_P(TrajectoryDoublePoints, ArgumentErrorsAsTheEngineCall) {
  std::mt19937_64 rng(32);
  const Track tr = sweep(rng, 4, glm::dvec3(0.0));
  std::vector<glm::dvec3> in(5, glm::dvec3(1, 2, 3)), out(5);
  std::vector<float> times(5, 0.01f);
  std::vector<float> shortTimes(4, 0.01f);
  EXPECT_THROW(transformInterpolatedDoublePoints(engine(), tr.times, tr.poses, shortTimes, in, out), Error);
  times[3] = 1.0f;  // after the last pose
  try {
    transformInterpolatedDoublePoints(engine(), tr.times, tr.poses, times, in, out);
    ADD_FAILURE() << "a time after the last pose was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("query time 3"), std::string::npos) << e.what();
  }
  // Clamped: the last pose.
  transformInterpolatedDoublePoints(engine(), tr.times, tr.poses, times, in, out, {OutOfRange::Clamp, 0.0});
  EXPECT_LE(glm::length(out[3] - tr.poses.back().apply(in[3])), 1e-5);
  std::vector<double> oneTime{0.0};
  std::vector<Pose> onePose{tr.poses[0]};
  EXPECT_THROW(transformInterpolatedDoublePoints(engine(), oneTime, onePose, times, in, out), Error);
}

// The host's part alone, in double: a few DBL_EPSILON |p| from the oracle at any time.
TEST(PoseTrack, AgreesWithTheLongDoubleOracle) {
  std::mt19937_64 rng(33);
  const Track tr = sweep(rng, 17, glm::dvec3(-2e6, 3e6, 10));
  const ref::PoseTrack track(tr.times, tr.poses);
  std::uniform_real_distribution<double> when(-0.01, 0.11), u(-1, 1);
  double worst = 0;
  for (int i = 0; i < 100000; ++i) {
    const double t = i < 17 ? tr.times[static_cast<std::size_t>(i)] : when(rng);
    const glm::dvec3 p = glm::dvec3(4e6, 1e6, -5e5) + glm::dvec3(u(rng), u(rng), u(rng)) * 1e3;
    const glm::dvec3 exact = deskewKeyframesExact(tr.times, tr.rotations, tr.translations, t, p, false);
    const double e = glm::length(track.apply(t, p) - exact);
    worst = std::max(worst, e / (DBL_EPSILON * (glm::length(p) + glm::length(tr.translations[0]) + glm::length(exact))));
  }
  std::printf("[ measured ] PoseTrack: max error %.3g DBL_EPSILON (|p| + |T| + |p'|)\n", worst);
  EXPECT_LE(worst, 16.0);
  const ref::PoseTrack::Where first = track.locate(tr.times[0]), mid = track.locate(tr.times[5]),
                              last = track.locate(tr.times.back() + 1);
  EXPECT_EQ(first.segment, 0u);
  EXPECT_EQ(first.u, 0.0);
  EXPECT_EQ(mid.segment, 4u);  // SciPy: searchsorted(times, t) - 1
  EXPECT_EQ(mid.u, 1.0);
  EXPECT_EQ(last.segment, 15u);
  EXPECT_EQ(last.u, 1.0);
}

}  // namespace
}  // namespace vkrot::test
