// The CPU fast path's rotation spline (src/cpufast/spline_simd.cpp) on every SIMD target this CPU
// can run (Highway's AVX3, AVX2, SSE4, SSSE3 and the x86-64 baseline), forced one at a time with
// hwy::SetSupportedTargetsForTest: each test asserts first that the spline's dispatch table calls
// the forced target, then checks rotations, angular velocity and acceleration against the
// long-double oracle of SciPy RotationSpline's definition (tests/support/spline_oracle.hpp) with
// engine.hpp's bounds (quat_spline.glsl), against the scalar reference (Backend::Cpu), and that
// each query's result does not depend on the thread count or on its neighbours. The measured
// maxima are printed. (traj_spline_test runs the same bounds on the best target with larger
// batches; the kernel is not the reference's bits: its sin/cos are math-inl.h's.)
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <hwy/targets.h>

#include "cpufast/cpufast.hpp"
#include "support/checks.hpp"
#include "support/double_reference.hpp"
#include "support/engines.hpp"
#include "support/random_data.hpp"
#include "support/random_track.hpp"
#include "support/simd_targets.hpp"
#include "support/spline_oracle.hpp"
#include "vkrot/bounds.hpp"
#include "vkrot/engine.hpp"
#include "vkrot/pose.hpp"
#include "vkrot/reference_spline.hpp"

namespace vkrot::test {
namespace {

// engine.hpp's rotationSpline bounds, float32 against the oracle.
constexpr double kRotationBound = 2e-6;      // rad on the unit 3-sphere
constexpr double kVelocityBound = 2e-6;      // times W, the largest rate at the knots
constexpr double kAccelerationBound = 2e-6;  // times W^2 + G, G the largest |v''| at the knots
// Queries per accuracy batch: whole vectors of every width and a partial one.
constexpr std::size_t kCheckN = 4099;

struct Outputs {
  std::vector<glm::quat> q;
  std::vector<glm::vec3> w, a;
};

Outputs run(Engine& e, const Track& tr, const std::vector<float>& times, const KeyframeOptions& options = {}) {
  Outputs r{std::vector<glm::quat>(times.size()), std::vector<glm::vec3>(times.size()),
            std::vector<glm::vec3>(times.size())};
  e.rotationSpline(tr.times, tr.rotations, times, {r.q, r.w, r.a}, options);
  return r;
}

bool sameBits(const Outputs& x, const Outputs& y) {
  return x.q.size() == y.q.size() && std::memcmp(x.q.data(), y.q.data(), x.q.size() * sizeof(glm::quat)) == 0 &&
         std::memcmp(x.w.data(), y.w.data(), x.w.size() * sizeof(glm::vec3)) == 0 &&
         std::memcmp(x.a.data(), y.a.data(), x.a.size() * sizeof(glm::vec3)) == 0;
}

class SplineIsa : public ::testing::TestWithParam<std::int64_t> {
 protected:
  void SetUp() override {
    hwy::SetSupportedTargetsForTest(GetParam());
    ASSERT_EQ(cpufast::dispatchedTargets().spline, GetParam())
        << "spline kernel: " << hwy::TargetName(cpufast::dispatchedTargets().spline);
  }
  void TearDown() override { hwy::SetSupportedTargetsForTest(0); }
  std::string label(const std::string& what) const { return std::string(hwy::TargetName(GetParam())) + " " + what; }

  // CpuFast and Cpu against the oracle; CpuFast within twice the bounds of Cpu.
  void check(const std::string& what, const Track& tr, const std::vector<float>& times,
             const KeyframeOptions& options = {}) {
    const Outputs fast = run(cpuFastEngine(), tr, times, options);
    const Outputs ref = run(cpuEngine(), tr, times, options);
    const SplineOracle oracle(tr.times, tr.rotations);
    const double w = oracle.rateScale(), g = w * w + oracle.secondDerivativeScale();
    const double first = tr.times.front(), last = tr.times.back();
    ErrorStats angle, norm, vel, acc, vsCpu;
    std::size_t failures = 0;
    for (std::size_t i = 0; i < times.size(); ++i) {
      const long double t = std::clamp<long double>((long double)options.timeOrigin + times[i], first, last);
      const SplineOracle::Sample exact = oracle.at(t);
      const double ae = rotationAngleBetween(toDouble(fast.q[i]), exact.rotation);
      const double n = std::abs(glm::length(toDouble(fast.q[i])) - 1.0) / kEps;
      const double we = glm::length(glm::dvec3(fast.w[i]) - exact.velocity) / w;
      const double xe = glm::length(glm::dvec3(fast.a[i]) - exact.acceleration) / g;
      const double dq = rotationAngleBetween(toDouble(fast.q[i]), toDouble(ref.q[i]));
      const double dw = glm::length(glm::dvec3(fast.w[i]) - glm::dvec3(ref.w[i])) / w;
      const double dx = glm::length(glm::dvec3(fast.a[i]) - glm::dvec3(ref.a[i])) / g;
      angle.add(ae, i);
      norm.add(n, i);
      vel.add(we, i);
      acc.add(xe, i);
      vsCpu.add(std::max({dq / kRotationBound, dw / kVelocityBound, dx / kAccelerationBound}), i);
      const bool ok = ae <= kRotationBound && n <= kSlerpNormBoundEps && we <= kVelocityBound &&
                      xe <= kAccelerationBound && dq <= 2 * kRotationBound && dw <= 2 * kVelocityBound &&
                      dx <= 2 * kAccelerationBound;
      if (!ok && failures++ < 5) {
        ADD_FAILURE() << label(what) << " query " << i << " (t = " << times[i] << "): angle " << ae << " rad, norm "
                      << n << " eps, velocity " << we << " W, acceleration " << xe << " (W^2+G); vs Cpu " << dq
                      << " rad, " << dw << " W, " << dx << " (W^2+G)";
      }
    }
    std::printf(
        "[ measured ] %s: %zu queries, K = %zu; rotation %s; | |q|-1 | max %.3g eps; velocity max %.3g W; "
        "acceleration max %.3g (W^2+G); vs Cpu max %.3g of the bound\n",
        label(what).c_str(), times.size(), tr.times.size(), angle.summary("rad").c_str(), norm.max, vel.max, acc.max,
        vsCpu.max);
    EXPECT_EQ(failures, 0u) << label(what);
  }
};

INSTANTIATE_TEST_SUITE_P(Targets, SplineIsa, ::testing::ValuesIn(runnableTargets()), targetTestName);

std::vector<float> randomTimes(RandomData& rng, const Track& tr, std::size_t n, double lo, double hi,
                               double origin = 0.0) {
  std::vector<float> times(n);
  for (float& t : times) t = static_cast<float>(rng.uniform(tr.times.front() + lo, tr.times.back() + hi) - origin);
  return times;
}

TEST_P(SplineIsa, RandomQueriesAgainstTheOracle) {
  RandomData rng(41);
  const Track tr = randomTrack(rng, 32, 0.0, 0.05, 1.0, 2.0);
  std::vector<float> times = randomTimes(rng, tr, kCheckN, 0.0, 0.0);
  check("32 keys, steps to 2 rad", tr, times);
  std::sort(times.begin(), times.end());
  check("32 keys, sorted", tr, times);
  const Track large = randomTrack(rng, 200, -5.0, 0.02, 0.2, 2.5);  // theta >= 2: the closed forms
  check("200 keys, steps to 2.5 rad", large, randomTimes(rng, large, kCheckN, 0.0, 0.0));
  const Track still = randomTrack(rng, 20, 0.0, 0.01, 0.1, 1e-5);  // theta tiny: the series and sinc's
  check("20 keys, steps to 1e-5 rad", still, randomTimes(rng, still, kCheckN, 0.0, 0.0));
  const Track two = randomTrack(rng, 2, 1.0, 0.5, 0.5, 1.0);  // one segment: no search
  check("2 keys", two, randomTimes(rng, two, 100, 0.0, 0.0));
}

// The keyframe times themselves (the search's ties: the segment that starts there, u = 0), one
// float before each, far-from-zero origins and clamped times outside the range.
TEST_P(SplineIsa, KnotsOriginsAndClamp) {
  RandomData rng(42);
  Track tr = randomTrack(rng, 12, 0.0, 0.1, 1.0, 2.0);
  for (std::size_t i = 0; i < tr.times.size(); ++i) tr.times[i] = 0.25 * double(i * i) + 0.5 * double(i);
  std::vector<float> times;
  for (double t : tr.times) {
    times.push_back(static_cast<float>(t));
    times.push_back(std::nextafter(static_cast<float>(t), -1e9f));
  }
  times.erase(times.begin() + 1);  // before the first keyframe
  check("keyframe times", tr, times);
  const Outputs out = run(cpuFastEngine(), tr, times);
  for (std::size_t i = 0; i < tr.times.size(); ++i) {
    EXPECT_LE(rotationAngleBetween(toDouble(out.q[2 * i == 0 ? 0 : 2 * i - 1]), tr.rotations[i]), kRotationBound)
        << label("keyframe ") << i;
  }
  const double origin = 1.7e9;
  const Track far = randomTrack(rng, 20, origin + 0.25, 0.005, 0.1, 0.5);
  check("origin 1.7e9 s", far, randomTimes(rng, far, kCheckN, 0.0, 0.0, origin), {OutOfRange::Error, origin});
  check("clamped", tr, randomTimes(rng, tr, kCheckN, -2.0, 2.0), {OutOfRange::Clamp, 0.0});
}

// Each query on its own: the same bits for 1, 2 and 3 threads (split points leave partial
// vectors) and for a query alone (the padded tail) as in the batch.
TEST_P(SplineIsa, SameBitsForEveryThreadCountAndAlone) {
  RandomData rng(43);
  const Track tr = randomTrack(rng, 32, 0.0, 0.05, 1.0, 2.0);
  const std::vector<float> times = randomTimes(rng, tr, 150007, 0.0, 0.0);
  const Outputs base = run(cpuFastEngine(), tr, times);
  for (unsigned threads : {1u, 2u, 3u}) {
    Engine e = makeEngine(Backend::CpuFast, threads);
    EXPECT_TRUE(sameBits(run(e, tr, times), base)) << label("threads = ") << threads;
  }
  for (std::size_t i = 0; i < times.size(); i += 15013) {
    const Outputs one = run(cpuFastEngine(), tr, {times[i]});
    EXPECT_EQ(0, std::memcmp(&one.q[0], &base.q[i], sizeof(glm::quat))) << label("query ") << i;
    EXPECT_EQ(0, std::memcmp(&one.w[0], &base.w[i], sizeof(glm::vec3))) << label("query ") << i;
    EXPECT_EQ(0, std::memcmp(&one.a[0], &base.a[i], sizeof(glm::vec3))) << label("query ") << i;
  }
}

// The spline de-skew (deskew_keyframes with KeyframeRotation::Spline) against the reference's:
// each is within engine.hpp's bound of the exact de-skew ((4e-6 + 8.5 eps) |p| + 1.5 eps |T_s| +
// 2 eps |dT_s|; traj_deskew_spline_test checks that against the oracle), so the two within twice
// it; packed xyz and xyzw (w copied), with and without the translation, in place.
TEST_P(SplineIsa, DeskewMatchesTheReference) {
  RandomData rng(44);
  const Track tr = randomTrack(rng, 24, 0.0, 0.05, 1.0, 2.0);
  std::vector<Pose> poses;
  double tMax = 0;
  for (const glm::dquat& q : tr.rotations) {
    poses.push_back(Pose::fromRotation(q, rng.direction() * rng.uniform(0, 100)));
    tMax = std::max(tMax, glm::length(poses.back().translation));
  }
  const std::vector<float> times = randomTimes(rng, tr, kCheckN, 0.0, 0.0);
  const KeyframeOptions options{OutOfRange::Clamp, 0.0, KeyframeRotation::Spline};
  for (bool rotateOnly : {false, true}) {
    std::vector<glm::vec3> p3(kCheckN), f3(kCheckN), c3(kCheckN);
    std::vector<glm::vec4> p4(kCheckN), f4(kCheckN), c4(kCheckN);
    for (std::size_t i = 0; i < kCheckN; ++i) {
      p3[i] = rng.point();
      p4[i] = glm::vec4(p3[i], float(i));
    }
    cpuFastEngine().transformInterpolated(tr.times, poses, times, p3, f3, options, rotateOnly);
    cpuEngine().transformInterpolated(tr.times, poses, times, p3, c3, options, rotateOnly);
    cpuFastEngine().transformInterpolated(tr.times, poses, times, p4, f4, options, rotateOnly);
    cpuEngine().transformInterpolated(tr.times, poses, times, p4, c4, options, rotateOnly);
    std::vector<glm::vec3> inPlace = p3;
    cpuFastEngine().transformInterpolated(tr.times, poses, times, inPlace, options, rotateOnly);
    EXPECT_EQ(0, std::memcmp(inPlace.data(), f3.data(), kCheckN * sizeof(glm::vec3))) << label("in place");
    double worst = 0;
    std::size_t failures = 0;
    for (std::size_t i = 0; i < kCheckN; ++i) {
      const double bound = 2 * ((bounds::kDeskewSplineRotation + 8.5 * kEps) * glm::length(glm::dvec3(p3[i])) +
                                (rotateOnly ? 0.0 : 7 * kEps * tMax));
      const double e3 = glm::length(glm::dvec3(f3[i]) - glm::dvec3(c3[i]));
      const double e4 = glm::length(glm::dvec3(glm::vec3(f4[i])) - glm::dvec3(glm::vec3(c4[i])));
      worst = std::max(worst, std::max(e3, e4) / bound);
      EXPECT_EQ(0, std::memcmp(&f4[i], &f3[i], sizeof(glm::vec3))) << label("xyzw vs xyz, point ") << i;
      EXPECT_EQ(f4[i].w, p4[i].w) << label("w, point ") << i;
      if (!(e3 <= bound && e4 <= bound) && failures++ < 5) {
        ADD_FAILURE() << label("de-skew point ") << i << ": " << e3 << " / " << e4 << " from the reference, bound "
                      << bound;
      }
    }
    std::printf("[ measured ] %s spline de-skew%s vs the reference: max %.3g of twice the bound\n",
                label("").c_str(), rotateOnly ? " (rotate only)" : "", worst);
  }
}

}  // namespace
}  // namespace vkrot::test
