// De-skew along K keyframe poses (Engine::transformInterpolated with keyframes,
// deskew_keyframes.comp) on every backend against the long-double oracle of the double poses
// (tests/support/trajectory_oracle.hpp) and the Cpu reference: >= 1 M seeded points, both point
// layouts, in place, rotateOnly, clamp and errors. Bound (engine.hpp), eps = FLT_EPSILON:
// (1.6e-6 + 8.5 eps) |p| + 1.5 eps |T_s| + 2 eps |dT_s|; the measured maximum is printed as a
// fraction of it.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "support/checks.hpp"
#include "support/double_reference.hpp"
#include "support/engines.hpp"
#include "support/gpu_environment.hpp"
#include "support/random_data.hpp"
#include "support/trajectory_oracle.hpp"
#include "vkrot/engine.hpp"

namespace vkrot::test {
namespace {

struct PoseTrack {
  std::vector<double> times;
  std::vector<Pose> poses;
  std::vector<glm::dquat> rotations;
  std::vector<glm::dvec3> translations;
};

// A LiDAR-like sweep: K poses over [0, 0.1] s, small rotation steps, translations of metres.
PoseTrack randomSweep(RandomData& rng, std::size_t k, double maxStep, double metres) {
  PoseTrack tr;
  glm::dquat q = ref::quatFromXyzw<double>(0, 0, 0, 1);
  glm::dvec3 t = rng.direction() * metres;
  double time = 0.0;
  for (std::size_t i = 0; i < k; ++i) {
    tr.times.push_back(time);
    tr.rotations.push_back(q);
    tr.translations.push_back(t);
    tr.poses.push_back(Pose::fromRotation(q, t));
    time += rng.uniform(0.5, 1.5) * 0.1 / double(k);
    q = glm::normalize(ref::fromAxisAngle<double>(rng.direction(), rng.uniform(0, maxStep)) * q);
    t += rng.direction() * rng.uniform(0, metres / double(k));
  }
  return tr;
}

class DeskewKeyframes : public BackendTest {
 protected:
  std::size_t batch() const { return GetParam() == Backend::Cpu ? std::size_t(1) << 16 : std::size_t(1) << 20; }
  std::string label(const std::string& what) const { return std::string(toString(GetParam())) + " " + what; }

  template <class P>
  void check(const std::string& what, const PoseTrack& tr, const std::vector<P>& pts, const std::vector<float>& times,
             bool rotateOnly) {
    std::vector<P> out(pts.size()), ref(pts.size()), inPlace = pts;
    engine().transformInterpolated(tr.times, tr.poses, times, pts, out, {}, rotateOnly);
    cpuEngine().transformInterpolated(tr.times, tr.poses, times, pts, ref, {}, rotateOnly);
    engine().transformInterpolated(tr.times, tr.poses, times, std::span<P>(inPlace), {}, rotateOnly);
    EXPECT_EQ(0, std::memcmp(inPlace.data(), out.data(), out.size() * sizeof(P))) << label(what) << ": in place differs";
    double worst = 0;
    std::size_t failures = 0;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const glm::dvec3 p = xyz(pts[i]);
      const glm::dvec3 exact = deskewKeyframesExact(tr.times, tr.rotations, tr.translations, times[i], p, rotateOnly);
      // The segment's translation magnitudes (any segment: bound by the largest).
      double tMax = 0, dMax = 0;
      for (std::size_t s = 0; s + 1 < tr.translations.size(); ++s) {
        tMax = std::max(tMax, glm::length(tr.translations[s]));
        dMax = std::max(dMax, glm::length(tr.translations[s + 1] - tr.translations[s]));
      }
      const double bound = (1.6e-6 + (rotateOnly ? 8.0 : 8.5) * kEps) * glm::length(p) +
                           (rotateOnly ? 0.0 : 1.5 * kEps * tMax + 2 * kEps * dMax);
      const double e = std::max(glm::length(xyz(out[i]) - exact), glm::length(xyz(ref[i]) - exact));
      worst = std::max(worst, e / bound);
      if (!(e <= bound) && failures++ < 5) {
        ADD_FAILURE() << label(what) << " point " << i << ": error " << e << " > bound " << bound;
      }
      if constexpr (sizeof(P) == sizeof(glm::vec4)) {
        if (std::memcmp(&out[i].w, &pts[i].w, 4) != 0 && failures++ < 5) ADD_FAILURE() << "w not copied at " << i;
      }
    }
    if (pts.size() >= 1000) {
      std::printf("[ measured ] %s: %zu points, max error %.3g of the bound\n", label(what).c_str(), pts.size(), worst);
    }
    EXPECT_EQ(failures, 0u) << label(what);
  }
};

INSTANTIATE_TEST_SUITE_P(Backends, DeskewKeyframes, ::testing::Values(Backend::Vulkan, Backend::CpuFast, Backend::Cpu),
                         backendName);

TEST_P(DeskewKeyframes, SweepOf32PosesPackedAndXyzw) {
  RandomData rng(21);
  const PoseTrack tr = randomSweep(rng, 32, 0.05, 2.0);
  const std::size_t n = batch();
  std::vector<glm::vec3> pts(n);
  std::vector<glm::vec4> pts4(n / 4);
  std::vector<float> times(n);
  for (std::size_t i = 0; i < n; ++i) {
    pts[i] = rng.point(1e-2, 1e2);
    times[i] = static_cast<float>(rng.uniform(tr.times.front(), tr.times.back()));
    if (i < pts4.size()) pts4[i] = glm::vec4(pts[i], float(i));
  }
  check("32 poses, vec3", tr, pts, times, false);
  check("32 poses, vec3, rotateOnly", tr, pts, times, true);
  std::vector<float> times4(times.begin(), times.begin() + static_cast<std::ptrdiff_t>(pts4.size()));
  check("32 poses, vec4", tr, pts4, times4, false);
}

TEST_P(DeskewKeyframes, TwoPosesAgreeWithTheTwoPoseForm) {
  RandomData rng(22);
  const PoseTrack tr = randomSweep(rng, 2, 0.3, 2.0);
  std::vector<glm::vec3> pts(4099), a(pts.size()), b(pts.size());
  std::vector<float> times(pts.size()), tau(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    pts[i] = rng.point(1e-2, 1e2);
    times[i] = static_cast<float>(rng.uniform(tr.times[0], tr.times[1]));
    tau[i] = static_cast<float>((double(times[i]) - tr.times[0]) / (tr.times[1] - tr.times[0]));
  }
  check("2 poses", tr, pts, times, false);
  engine().transformInterpolated(tr.times, tr.poses, times, pts, a);
  engine().transformInterpolated(tr.poses[0], tr.poses[1], tau, pts, b);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    EXPECT_LE(glm::length(glm::dvec3(a[i]) - glm::dvec3(b[i])), 4e-6 * glm::length(glm::dvec3(pts[i])) + 1e-5)
        << "point " << i;
  }
}

TEST_P(DeskewKeyframes, OutOfRangeNamesThePointOrClamps) {
  RandomData rng(23);
  const PoseTrack tr = randomSweep(rng, 5, 0.05, 1.0);
  std::vector<glm::vec3> pts(10, glm::vec3(1, 2, 3)), out(10);
  std::vector<float> times(10, float(tr.times[1]));
  times[7] = float(tr.times.back()) + 1.0f;
  try {
    engine().transformInterpolated(tr.times, tr.poses, times, pts, out);
    ADD_FAILURE() << "a time past the last pose was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::InvalidArgument);
    EXPECT_NE(std::string(e.what()).find("query time 7"), std::string::npos) << e.what();
  }
  EXPECT_THROW(engine().transformInterpolatedAsync(tr.times, tr.poses, times, pts, out).wait(), Error);
  engine().transformInterpolatedAsync(tr.times, tr.poses, times, pts, out, {OutOfRange::Clamp, 0.0}).wait();
  const glm::dvec3 last = tr.poses.back().apply(glm::dvec3(1, 2, 3));
  EXPECT_LE(glm::length(glm::dvec3(out[7]) - last), 1e-5);
  std::vector<float> shortTimes(9);
  EXPECT_THROW(engine().transformInterpolated(tr.times, tr.poses, shortTimes, pts, out), Error);
}

}  // namespace
}  // namespace vkrot::test
