// KeyframeOptions::solvedSpline (the spline solved once, handed to many calls, as the point-cloud
// job does for its chunks and time windows) on every backend: the spline de-skew and
// rotationSpline give the very bits of the calls that solve for themselves, a cloud cut into
// chunks gives the whole call's bits, and a solution of other keyframes is refused.
#include <cstring>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "support/engines.hpp"
#include "support/gpu_environment.hpp"
#include "support/random_data.hpp"
#include "vkrot/engine.hpp"
#include "vkrot/pose.hpp"
#include "vkrot/reference_spline.hpp"

namespace vkrot::test {
namespace {

struct Track {
  std::vector<double> times;
  std::vector<Pose> poses;
  std::vector<glm::dquat> rotations;
};

Track randomTrack(RandomData& rng, std::size_t k) {
  Track tr;
  glm::dquat q = glm::dquat(rng.unitQuat());
  double t = 0.0;
  for (std::size_t i = 0; i < k; ++i) {
    tr.times.push_back(t);
    tr.poses.push_back(Pose::fromRotation(q, rng.direction() * rng.uniform(0, 10)));
    tr.rotations.push_back(tr.poses.back().rotation);  // what the de-skew reads
    t += rng.uniform(0.05, 0.5);
    q = glm::normalize(ref::fromAxisAngle<double>(rng.direction(), rng.uniform(0, 1.5)) * q);
  }
  return tr;
}

using SolvedSpline = BackendTest;
INSTANTIATE_TEST_SUITE_P(Backends, SolvedSpline, ::testing::Values(Backend::Vulkan, Backend::CpuFast, Backend::Cpu),
                         backendName);

TEST_P(SolvedSpline, SameBitsAsSolvingPerCallAndChunkedAsWhole) {
  RandomData rng(61);
  const Track tr = randomTrack(rng, 40);
  const std::size_t n = 10007;
  std::vector<glm::vec3> points(n);
  std::vector<float> times(n);
  for (std::size_t i = 0; i < n; ++i) {
    points[i] = rng.point();
    times[i] = static_cast<float>(rng.uniform(tr.times.front(), tr.times.back()) - 3.0);
  }
  const ref::RotationSplineSolution solved = ref::solveRotationSpline(tr.times, tr.rotations);
  const KeyframeOptions solving{OutOfRange::Clamp, 3.0, KeyframeRotation::Spline};
  KeyframeOptions given = solving;
  given.solvedSpline = &solved;
  std::vector<glm::vec3> whole(n), once(n), chunked(n);
  engine().transformInterpolated(tr.times, tr.poses, times, points, whole, solving);
  engine().transformInterpolated(tr.times, tr.poses, times, points, once, given);
  EXPECT_EQ(0, std::memcmp(whole.data(), once.data(), n * sizeof(glm::vec3)));
  // Chunks of 1500 points (the last one partial), each its own call with the one solution.
  for (std::size_t b = 0; b < n; b += 1500) {
    const std::size_t m = std::min<std::size_t>(1500, n - b);
    engine().transformInterpolated(tr.times, tr.poses, std::span(times).subspan(b, m),
                                   ConstPointSpan(std::span<const glm::vec3>(points).subspan(b, m)),
                                   PointSpan(std::span(chunked).subspan(b, m)), given, true);
  }
  std::vector<glm::vec3> wholeRotateOnly(n);
  engine().transformInterpolated(tr.times, tr.poses, times, points, wholeRotateOnly, solving, true);
  EXPECT_EQ(0, std::memcmp(wholeRotateOnly.data(), chunked.data(), n * sizeof(glm::vec3)));
  // rotationSpline too.
  std::vector<glm::quat> q0(n), q1(n);
  std::vector<glm::vec3> w0(n), w1(n);
  engine().rotationSpline(tr.times, tr.rotations, times, {q0, w0, {}}, solving);
  engine().rotationSpline(tr.times, tr.rotations, times, {q1, w1, {}}, given);
  EXPECT_EQ(0, std::memcmp(q0.data(), q1.data(), n * sizeof(glm::quat)));
  EXPECT_EQ(0, std::memcmp(w0.data(), w1.data(), n * sizeof(glm::vec3)));
}

TEST_P(SolvedSpline, ASolutionOfOtherKeyframesIsRefused) {
  RandomData rng(62);
  const Track tr = randomTrack(rng, 8);
  const std::vector<float> times{0.5f};
  std::vector<glm::vec3> p(1, glm::vec3(1, 2, 3)), out(1);
  std::vector<glm::quat> q(1);
  auto refused = [&](const ref::RotationSplineSolution& s, const std::string& words) {
    KeyframeOptions o{OutOfRange::Clamp, 0.0, KeyframeRotation::Spline, &s};
    for (int call = 0; call < 2; ++call) {
      try {
        if (call == 0) engine().transformInterpolated(tr.times, tr.poses, times, p, out, o);
        if (call == 1) engine().rotationSpline(tr.times, tr.rotations, times, {q, {}, {}}, o);
        ADD_FAILURE() << "accepted; expected: " << words;
      } catch (const Error& e) {
        EXPECT_EQ(e.kind(), Error::Kind::InvalidArgument);
        EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
      }
    }
  };
  std::vector<double> shifted = tr.times;
  shifted[3] += 1e-9;
  refused(ref::solveRotationSpline(shifted, tr.rotations), "not solved for these keyframe times");
  refused(ref::solveRotationSpline(std::span(tr.times).first(7), std::span(tr.rotations).first(7)),
          "not solved for these keyframe times");
  std::vector<glm::dquat> turned = tr.rotations;
  turned[5] = glm::normalize(ref::fromAxisAngle<double>(glm::dvec3(0, 0, 1), 1e-6) * turned[5]);
  refused(ref::solveRotationSpline(tr.times, turned), "keyframe 5 differs");
  // The same rotations with other signs and lengths are the same keyframes.
  std::vector<glm::dquat> scaled = tr.rotations;
  scaled[2] = -2.0 * scaled[2];
  const ref::RotationSplineSolution same = ref::solveRotationSpline(tr.times, tr.rotations);
  Track other = tr;
  other.rotations = scaled;
  other.poses[2] = Pose::fromRotation(scaled[2], tr.poses[2].translation);
  KeyframeOptions o{OutOfRange::Clamp, 0.0, KeyframeRotation::Spline, &same};
  EXPECT_NO_THROW(engine().rotationSpline(other.times, other.rotations, times, {q, {}, {}}, o));
}

}  // namespace
}  // namespace vkrot::test
