// The cubic rotation spline (Engine::rotationSpline, rotation_spline.comp) and squad
// (Engine::squadKeyframes, squad_keyframes.comp) on every backend (Vulkan, CpuFast, Cpu):
// against the long-double oracle of SciPy RotationSpline's definition
// (tests/support/spline_oracle.hpp) and glm::squad in double, and against known answers: the
// spline passes through the keyframes, is C2 at the knots, reproduces a constant-rate rotation
// with zero acceleration and SciPy's two-keyframe case; its angular velocity and acceleration are
// the finite differences of the oracle's rotation and velocity. Bounds (quat_spline.glsl) below;
// the measured maxima are printed.
#define GLM_ENABLE_EXPERIMENTAL
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include <glm/gtx/quaternion.hpp>
#include <gtest/gtest.h>

#include "support/checks.hpp"
#include "support/double_reference.hpp"
#include "support/engines.hpp"
#include "support/gpu_environment.hpp"
#include "support/random_data.hpp"
#include "support/random_track.hpp"
#include "support/spline_oracle.hpp"
#include "vkrot/engine.hpp"
#include "vkrot/reference_spline.hpp"

namespace vkrot::test {
namespace {

// Bounds, float32 against the oracle (see quat_spline.glsl).
constexpr double kRotationBound = 2e-6;      // rad on the unit 3-sphere
constexpr double kVelocityBound = 2e-6;      // times W, the largest rate at the knots
constexpr double kAccelerationBound = 2e-6;  // times W^2 + G, G the largest |v''| at the knots
constexpr double kSquadBound = 8e-7;         // rad on the unit 3-sphere, against glm::squad (double)

glm::dvec3 dv(const glm::vec3& v) { return glm::dvec3(v); }

std::vector<float> randomTimes(RandomData& rng, const Track& tr, std::size_t n, double origin = 0.0) {
  std::vector<float> times(n);
  for (float& t : times) t = static_cast<float>(rng.uniform(tr.times.front(), tr.times.back()) - origin);
  return times;
}

struct SplineResult {
  std::vector<glm::quat> q;
  std::vector<glm::vec3> w, a;
};

class RotationSpline : public BackendTest {
 protected:
  std::size_t batch() const { return GetParam() == Backend::Cpu ? std::size_t(1) << 15 : std::size_t(1) << 18; }
  std::string label(const std::string& what) const { return std::string(toString(GetParam())) + " " + what; }

  SplineResult run(Engine& e, const Track& tr, const std::vector<float>& times, const KeyframeOptions& options = {}) {
    SplineResult r{std::vector<glm::quat>(times.size()), std::vector<glm::vec3>(times.size()),
                   std::vector<glm::vec3>(times.size())};
    e.rotationSpline(tr.times, tr.rotations, times, {r.q, r.w, r.a}, options);
    return r;
  }

  // Runs the queries on the backend and on the Cpu reference; checks both against the oracle.
  void check(const std::string& what, const Track& tr, const std::vector<float>& times, double origin = 0.0,
             OutOfRange outside = OutOfRange::Error) {
    const KeyframeOptions options{outside, origin};
    const SplineResult out = run(engine(), tr, times, options);
    const SplineResult ref = run(cpuEngine(), tr, times, options);
    const SplineOracle oracle(tr.times, tr.rotations);
    const double w = oracle.rateScale();
    const double g = w * w + oracle.secondDerivativeScale();
    ErrorStats angle, norm, vel, acc, vsCpu;
    std::size_t failures = 0;
    for (std::size_t i = 0; i < times.size(); ++i) {
      const SplineOracle::Sample exact = oracle.at((long double)origin + times[i]);
      const double ae = rotationAngleBetween(toDouble(out.q[i]), exact.rotation);
      const double ac = rotationAngleBetween(toDouble(ref.q[i]), exact.rotation);
      const double n = std::abs(glm::length(toDouble(out.q[i])) - 1.0) / kEps;
      const double we = glm::length(dv(out.w[i]) - exact.velocity) / w;
      const double wc = glm::length(dv(ref.w[i]) - exact.velocity) / w;
      const double xe = glm::length(dv(out.a[i]) - exact.acceleration) / g;
      const double xc = glm::length(dv(ref.a[i]) - exact.acceleration) / g;
      angle.add(ae, i);
      norm.add(n, i);
      vel.add(we, i);
      acc.add(xe, i);
      vsCpu.add(rotationAngleBetween(toDouble(out.q[i]), toDouble(ref.q[i])), i);
      const bool ok = ae <= kRotationBound && ac <= kRotationBound && n <= kSlerpNormBoundEps && we <= kVelocityBound &&
                      wc <= kVelocityBound && xe <= kAccelerationBound && xc <= kAccelerationBound;
      if (!ok && failures++ < 5) {
        ADD_FAILURE() << label(what) << " query " << i << " (t = " << times[i] << "): angle " << ae << " (Cpu " << ac
                      << ") rad, norm " << n << " eps, velocity " << we << " (Cpu " << wc << ") W, acceleration "
                      << xe << " (Cpu " << xc << ") (W^2+G)";
      }
    }
    if (times.size() >= 1000) {
      std::printf(
          "[ measured ] %s: %zu queries, K = %zu (oracle: %d sweeps); rotation %s; | |q|-1 | max %.3g eps; "
          "velocity max %.3g W (W = %.3g); acceleration max %.3g (W^2+G) (%.3g); vs Cpu max %.3g rad\n",
          label(what).c_str(), times.size(), tr.times.size(), oracle.iterations(), angle.summary("rad").c_str(),
          norm.max, vel.max, w, acc.max, g, vsCpu.max);
    }
    EXPECT_EQ(failures, 0u) << label(what);
  }
};

INSTANTIATE_TEST_SUITE_P(Backends, RotationSpline, ::testing::Values(Backend::Vulkan, Backend::CpuFast, Backend::Cpu),
                         backendName);

TEST_P(RotationSpline, RandomQueriesAgainstTheOracle) {
  RandomData rng(21);
  const Track tr = randomTrack(rng, 32, 0.0, 0.05, 1.0, 2.0);
  std::vector<float> times = randomTimes(rng, tr, batch());
  check("32 keys, random order", tr, times);
  std::sort(times.begin(), times.end());
  check("32 keys, sorted", tr, times);
}

TEST_P(RotationSpline, ManyKeysLargeSteps) {
  RandomData rng(22);
  const Track tr = randomTrack(rng, 200, -5.0, 0.02, 0.2, 2.5);
  check("200 keys, steps to 2.5 rad", tr, randomTimes(rng, tr, batch() / 2));
  const Track small = randomTrack(rng, 20, 0.0, 0.01, 0.1, 1e-5);  // nearly still: the series
  check("20 keys, steps to 1e-5 rad", small, randomTimes(rng, small, batch() / 4));
}

TEST_P(RotationSpline, FarFromZeroTimeOrigin) {
  RandomData rng(23);
  const double origin = 1.7e9;
  const Track tr = randomTrack(rng, 20, origin + 0.25, 0.005, 0.1, 0.5);
  check("origin 1.7e9 s", tr, randomTimes(rng, tr, batch() / 4, origin), origin);
}

// The double solve of the engine's table against the oracle's: the knot rates to 1e-12 W.
TEST_P(RotationSpline, HostSolveMatchesTheOracle) {
  RandomData rng(24);
  for (std::size_t k : {3u, 4u, 10u, 64u}) {
    const Track tr = randomTrack(rng, k, 1.0, 0.05, 1.0, 2.5);
    const ref::RotationSplineSolution sol = ref::solveRotationSpline(tr.times, tr.rotations);
    const SplineOracle oracle(tr.times, tr.rotations);
    double worst = 0;
    for (std::size_t i = 0; i < k; ++i) {
      worst = std::max(worst, glm::length(sol.rates[i] - oracle.knotRate(i)) / oracle.rateScale());
    }
    EXPECT_LE(worst, 1e-12) << "K = " << k;
    EXPECT_LT(sol.iterations, 100) << "K = " << k << ": the fixed-point iteration did not settle";
    std::printf("[ measured ] K = %zu: host knot rates vs oracle max %.3g W, %d sweeps\n", k, worst, sol.iterations);
  }
}

// Keyframes turning by nearly pi between gaps in a ratio of 100: SciPy's fixed-point iteration
// diverges (SciPy returns its 10th sweep); the engine refuses, naming the cause.
TEST_P(RotationSpline, DivergentSolveIsRefused) {
  Track tr;
  for (int i = 0; i < 12; ++i) {
    tr.times.push_back(i == 0 ? 0.0 : tr.times.back() + (i % 2 ? 1.0 : 0.01));
    tr.rotations.push_back(ref::fromAxisAngle<double>(glm::normalize(glm::dvec3(1, i % 3, 2)), 3.0 * i));
  }
  EXPECT_FALSE(ref::solveRotationSpline(tr.times, tr.rotations).converged);
  const std::vector<float> times{0.5f};
  std::vector<glm::quat> q(1);
  try {
    engine().rotationSpline(tr.times, tr.rotations, times, {q, {}, {}});
    ADD_FAILURE() << "a divergent solve was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::InvalidArgument);
    EXPECT_NE(std::string(e.what()).find("did not converge"), std::string::npos) << e.what();
  }
}

// Through the keyframes at their times, and C2 at the knots: the oracle's acceleration just
// before and at each knot agree (the definition's continuity), and so do the backend's (1 ulp of
// the time apart, within the float bound).
TEST_P(RotationSpline, ThroughTheKeyframesAndC2AtTheKnots) {
  RandomData rng(25);
  Track tr = randomTrack(rng, 12, 0.0, 0.1, 1.0, 2.0);
  for (std::size_t i = 0; i < tr.times.size(); ++i) tr.times[i] = 0.25 * double(i * i) + 0.5 * double(i);  // exact
  const SplineOracle oracle(tr.times, tr.rotations);
  const double w = oracle.rateScale(), g = w * w + oracle.secondDerivativeScale();
  std::vector<float> times;
  std::vector<std::size_t> at(tr.times.size()), before(tr.times.size());
  for (std::size_t i = 0; i < tr.times.size(); ++i) {
    if (i > 0) {
      before[i] = times.size();
      times.push_back(std::nextafter(static_cast<float>(tr.times[i]), -1e9f));
    }
    at[i] = times.size();
    times.push_back(static_cast<float>(tr.times[i]));
  }
  const SplineResult out = run(engine(), tr, times);
  for (std::size_t i = 0; i < tr.times.size(); ++i) {
    EXPECT_LE(rotationAngleBetween(toDouble(out.q[at[i]]), tr.rotations[i]), kRotationBound) << "keyframe " << i;
    if (i == 0 || i + 1 == tr.times.size()) continue;
    // Interior knot: at at[i] the right segment starts, at before[i] (one float earlier) the left one ends.
    const long double t = tr.times[i];
    const SplineOracle::Sample left = oracle.at(t - 1e-12L), right = oracle.at(t);
    EXPECT_LE(glm::length(left.acceleration - right.acceleration) / g, 1e-9) << "oracle, knot " << i;
    EXPECT_LE(glm::length(left.velocity - right.velocity) / w, 1e-9) << "oracle, knot " << i;
    EXPECT_LE(glm::length(dv(out.a[before[i]]) - dv(out.a[at[i]])) / g, 2 * kAccelerationBound) << "knot " << i;
    EXPECT_LE(glm::length(dv(out.w[before[i]]) - dv(out.w[at[i]])) / w, 2 * kVelocityBound) << "knot " << i;
  }
  check("keyframe times", tr, times);
}

// A constant body rate: q_i = q_0 exp(omega t_i) at uneven times is the spline exactly (the
// system's solution is omega at every knot): velocity omega, acceleration 0.
TEST_P(RotationSpline, ConstantRateIsReproducedWithZeroAcceleration) {
  const glm::dvec3 omega(0.3, -0.5, 0.8);
  const glm::dquat q0 = glm::normalize(ref::quatFromXyzw<double>(0.2, 0.4, -0.1, 0.9));
  Track tr;
  for (double t : {0.0, 0.3, 0.5, 1.4, 1.6, 3.0, 3.1, 4.5}) {
    tr.times.push_back(t);
    tr.rotations.push_back(q0 * ref::fromAxisAngle<double>(glm::normalize(omega), glm::length(omega) * t));
  }
  std::vector<float> times;
  for (int i = 0; i <= 4500; ++i) times.push_back(float(i) / 1000.0f);
  const SplineResult out = run(engine(), tr, times);
  const double w = glm::length(omega);
  double worstQ = 0, worstW = 0, worstA = 0;
  for (std::size_t i = 0; i < times.size(); ++i) {
    const glm::dquat exact = q0 * ref::fromAxisAngle<double>(glm::normalize(omega), w * double(times[i]));
    worstQ = std::max(worstQ, rotationAngleBetween(toDouble(out.q[i]), exact));
    worstW = std::max(worstW, glm::length(dv(out.w[i]) - omega) / w);
    worstA = std::max(worstA, glm::length(dv(out.a[i])) / (w * w));
  }
  std::printf("[ measured ] %s constant rate: rotation max %.3g rad, velocity max %.3g W, |acceleration| max %.3g W^2\n",
              toString(GetParam()), worstQ, worstW, worstA);
  EXPECT_LE(worstQ, kRotationBound);
  EXPECT_LE(worstW, kVelocityBound);
  EXPECT_LE(worstA, kAccelerationBound);
}

// SciPy's test_spline_2_rotations: two keyframes give the constant rate rotvec / dt.
TEST_P(RotationSpline, TwoKeyframesAreTheConstantRate) {
  const glm::dquat r1 = ref::fromAxisAngle<double>(glm::normalize(glm::dvec3(1, -2, 3)), 0.6);
  const Track tr{{0.0, 10.0}, {ref::quatFromXyzw<double>(0, 0, 0, 1), r1}};
  const ref::AxisAngle<double> aa = ref::toAxisAngle(r1);
  const glm::dvec3 rate = aa.axis * (aa.angle / 10.0);
  const std::vector<float> times{0.0f, 5.0f, 10.0f};
  const SplineResult out = run(engine(), tr, times);
  for (std::size_t i = 0; i < times.size(); ++i) {
    EXPECT_LE(glm::length(dv(out.w[i]) - rate) / glm::length(rate), kVelocityBound) << i;
    EXPECT_LE(glm::length(dv(out.a[i])), 1e-6 * glm::length(rate) * glm::length(rate)) << i;
  }
  EXPECT_LE(rotationAngleBetween(toDouble(out.q[1]), ref::fromAxisAngle<double>(aa.axis, aa.angle / 2)), kRotationBound);
}

// The velocity is the derivative of the rotation (in the rotating frame, omega = 2 vec(q^-1 dq/dt))
// and the acceleration that of the velocity: central differences of the oracle's rotation and
// velocity (h = 1e-6 of the time unit) against the backend's outputs.
TEST_P(RotationSpline, VelocityAndAccelerationAreTheDerivatives) {
  RandomData rng(26);
  const Track tr = randomTrack(rng, 10, 0.0, 0.2, 1.0, 1.5);
  const SplineOracle oracle(tr.times, tr.rotations);
  const double w = oracle.rateScale(), g = w * w + oracle.secondDerivativeScale();
  std::vector<float> times = randomTimes(rng, tr, 2000);
  const SplineResult out = run(engine(), tr, times);
  const long double h = 1e-6L;
  double worstW = 0, worstA = 0;
  for (std::size_t i = 0; i < times.size(); ++i) {
    const long double t = times[i];
    if (t - h < tr.times.front() || t + h > tr.times.back()) continue;
    const SplineOracle::Sample m = oracle.at(t - h), p = oracle.at(t + h), c = oracle.at(t);
    glm::dquat qm = m.rotation, qp = p.rotation;
    if (glm::dot(qm, c.rotation) < 0) qm = -qm;
    if (glm::dot(qp, c.rotation) < 0) qp = -qp;
    const glm::dquat dqdt = (qp - qm) * (1.0 / double(2 * h));
    const glm::dquat body = glm::conjugate(c.rotation) * dqdt;
    const glm::dvec3 omega = 2.0 * glm::dvec3(body.x, body.y, body.z);
    const glm::dvec3 alpha = (p.velocity - m.velocity) * (1.0 / double(2 * h));
    worstW = std::max(worstW, glm::length(dv(out.w[i]) - omega) / w);
    worstA = std::max(worstA, glm::length(dv(out.a[i]) - alpha) / g);
  }
  std::printf("[ measured ] %s vs finite differences: velocity max %.3g W, acceleration max %.3g (W^2+G)\n",
              toString(GetParam()), worstW, worstA);
  EXPECT_LE(worstW, kVelocityBound + 1e-8);
  EXPECT_LE(worstA, kAccelerationBound + 1e-6);
}

TEST_P(RotationSpline, SizesBatchedAndSplitAndEachOutputAlone) {
  RandomData rng(27);
  const Track tr = randomTrack(rng, 7, 0.0, 0.1, 1.0, 2.0);
  for (std::size_t n : {0u, 1u, 3u, 127u, 128u, 2047u, 65537u, 200003u}) {
    if (GetParam() == Backend::Cpu && n > 70000) continue;
    check("n = " + std::to_string(n), tr, randomTimes(rng, tr, n));
  }
  // One output at a time gives the same bits as all three together.
  const std::vector<float> times = randomTimes(rng, tr, 5000);
  const SplineResult all = run(engine(), tr, times);
  std::vector<glm::quat> q(times.size());
  std::vector<glm::vec3> w(times.size()), a(times.size());
  engine().rotationSpline(tr.times, tr.rotations, times, {q, {}, {}});
  engine().rotationSpline(tr.times, tr.rotations, times, {{}, w, {}});
  engine().rotationSpline(tr.times, tr.rotations, times, {{}, {}, a});
  EXPECT_EQ(0, std::memcmp(q.data(), all.q.data(), q.size() * sizeof(glm::quat)));
  EXPECT_EQ(0, std::memcmp(w.data(), all.w.data(), w.size() * sizeof(glm::vec3)));
  EXPECT_EQ(0, std::memcmp(a.data(), all.a.data(), a.size() * sizeof(glm::vec3)));
}

TEST_P(RotationSpline, ClampAndOutOfRange) {
  const Track tr{{1.0, 2.0, 4.0},
                 {ref::quatFromXyzw<double>(0, 0, 0, 1), ref::fromAxisAngle<double>(glm::dvec3(1, 0, 0), 1.0),
                  ref::fromAxisAngle<double>(glm::dvec3(0, 1, 0), 2.0)}};
  const std::vector<float> times{1.5f, 0.5f, 5.0f, 4.0f};
  std::vector<glm::quat> q(times.size());
  try {
    engine().rotationSpline(tr.times, tr.rotations, times, {q, {}, {}});
    ADD_FAILURE() << "a time before the first keyframe was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::InvalidArgument);
    EXPECT_NE(std::string(e.what()).find("query time 1 (0.5)"), std::string::npos) << e.what();
  }
  EXPECT_THROW(engine().rotationSplineAsync(tr.times, tr.rotations, times, {q, {}, {}}).wait(), Error);
  const SplineResult out = run(engine(), tr, times, {OutOfRange::Clamp, 0.0});
  EXPECT_LE(rotationAngleBetween(toDouble(out.q[1]), tr.rotations[0]), kRotationBound);
  EXPECT_LE(rotationAngleBetween(toDouble(out.q[2]), tr.rotations[2]), kRotationBound);
  // Clamped: every output at the end time (the velocity there is SciPy's end rate).
  EXPECT_EQ(0, std::memcmp(&out.w[2], &out.w[3], sizeof(glm::vec3)));
  EXPECT_EQ(0, std::memcmp(&out.a[1], &run(engine(), tr, {1.0f}).a[0], sizeof(glm::vec3)));
  check("clamped", tr, times, 0.0, OutOfRange::Clamp);
}

TEST_P(RotationSpline, AsyncTwinGivesTheSameBits) {
  RandomData rng(28);
  const Track tr = randomTrack(rng, 32, 0.0, 0.05, 1.0, 2.0);
  const std::vector<float> times = randomTimes(rng, tr, 100003);
  const SplineResult a = run(engine(), tr, times);
  SplineResult b{std::vector<glm::quat>(times.size()), std::vector<glm::vec3>(times.size()),
                 std::vector<glm::vec3>(times.size())};
  engine().rotationSplineAsync(tr.times, tr.rotations, times, {b.q, b.w, b.a}).wait();
  EXPECT_EQ(0, std::memcmp(a.q.data(), b.q.data(), a.q.size() * sizeof(glm::quat)));
  EXPECT_EQ(0, std::memcmp(a.w.data(), b.w.data(), a.w.size() * sizeof(glm::vec3)));
  EXPECT_EQ(0, std::memcmp(a.a.data(), b.a.data(), a.a.size() * sizeof(glm::vec3)));
}

TEST_P(RotationSpline, RejectsBadArguments) {
  const glm::dquat id = ref::quatFromXyzw<double>(0, 0, 0, 1);
  std::vector<float> times{0.5f, 0.25f};
  auto rejects = [&](std::vector<double> kt, std::vector<glm::dquat> kq, std::vector<float> t, std::size_t outSize,
                     const std::string& words) {
    std::vector<glm::vec3> o(outSize);
    try {
      engine().rotationSpline(kt, kq, t, {{}, o, {}});
      ADD_FAILURE() << "accepted; expected: " << words;
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), Error::Kind::InvalidArgument);
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
  };
  rejects({0.0}, {id}, times, 2, "at least 2 keyframes");
  rejects({0.0, 1.0}, {id}, times, 2, "keyframe rotations");
  rejects({0.0, 0.0}, {id, id}, times, 2, "strictly increasing");
  rejects({0.0, 1.0}, {id, glm::dquat(0, 0, 0, 0)}, times, 2, "keyframe 1's rotation");
  rejects({0.0, 1.0}, {id, id}, {0.5f, std::numeric_limits<float>::quiet_NaN()}, 2, "query time 1 is NaN");
  rejects({0.0, 1.0}, {id, id}, times, 3, "the angular velocity output has 3");
  // Outputs that share memory with the times or with each other.
  std::vector<glm::vec4> buf(2);
  std::span<glm::quat> asQuat(reinterpret_cast<glm::quat*>(buf.data()), 2);
  std::span<glm::vec3> asVec(reinterpret_cast<glm::vec3*>(buf.data()), 2);
  const std::vector<double> kt{0.0, 1.0};
  const std::vector<glm::dquat> kq{id, id};
  EXPECT_THROW(engine().rotationSpline(kt, kq, times, {asQuat, asVec, {}}), Error);
  std::span<const float> overTimes(reinterpret_cast<const float*>(buf.data()), 2);
  EXPECT_THROW(engine().rotationSpline(kt, kq, overTimes, {asQuat, {}, {}}), Error);
}

// --- squad

class SquadKeyframes : public BackendTest {
 protected:
  std::string label(const std::string& what) const { return std::string(toString(GetParam())) + " " + what; }
};

INSTANTIATE_TEST_SUITE_P(Backends, SquadKeyframes, ::testing::Values(Backend::Vulkan, Backend::CpuFast, Backend::Cpu),
                         backendName);

// glm::squad in double on the chained keyframes with glm::intermediate's controls (s_0 = q_0,
// s_(K-1) = q_(K-1)), at the same float query time.
glm::dquat glmSquad(const Track& tr, const std::vector<glm::dquat>& q, long double t) {
  const std::size_t k = tr.times.size();
  std::size_t i = 0;
  while (i + 2 < k && tr.times[i + 1] <= t) ++i;
  auto control = [&](std::size_t j) { return j == 0 || j + 1 == k ? q[j] : glm::intermediate(q[j - 1], q[j], q[j + 1]); };
  const double u = double((t - tr.times[i]) / (tr.times[i + 1] - tr.times[i]));
  return glm::squad(q[i], q[i + 1], control(i), control(i + 1), u);
}

TEST_P(SquadKeyframes, AgainstGlmSquadInDouble) {
  RandomData rng(31);
  for (double step : {0.3, 2.0}) {
    const Track tr = randomTrack(rng, 24, -1.0, 0.05, 1.0, step);
    const std::vector<glm::dquat> q = ref::chainHemispheres(tr.rotations);
    const std::vector<float> times = randomTimes(rng, tr, GetParam() == Backend::Cpu ? 1 << 15 : 1 << 18);
    std::vector<glm::quat> out(times.size()), ref(times.size());
    engine().squadKeyframes(tr.times, tr.rotations, times, out);
    cpuEngine().squadKeyframes(tr.times, tr.rotations, times, ref);
    ErrorStats angle, norm;
    std::size_t failures = 0;
    for (std::size_t i = 0; i < times.size(); ++i) {
      const glm::dquat exact = glmSquad(tr, q, times[i]);
      const double a = rotationAngleBetween(toDouble(out[i]), exact);
      const double ac = rotationAngleBetween(toDouble(ref[i]), exact);
      const double n = std::abs(glm::length(toDouble(out[i])) - 1.0) / kEps;
      angle.add(a, i);
      norm.add(n, i);
      if (!(a <= kSquadBound && ac <= kSquadBound && n <= kSlerpNormBoundEps) && failures++ < 5) {
        ADD_FAILURE() << label("squad") << " query " << i << ": angle " << a << " (Cpu " << ac << "), norm " << n;
      }
    }
    std::printf("[ measured ] %s squad, steps to %.1f rad: %zu queries, angle %s; | |q|-1 | max %.3g eps\n",
                toString(GetParam()), step, times.size(), angle.summary("rad").c_str(), norm.max);
    EXPECT_EQ(failures, 0u);
  }
}

// Known answers: the keyframes at their times; on one great circle at a constant rate the
// controls are the keyframes themselves and squad is slerp, i.e. the constant-rate rotation.
TEST_P(SquadKeyframes, KeyframesAndConstantRate) {
  RandomData rng(32);
  Track tr = randomTrack(rng, 9, 0.0, 0.1, 1.0, 2.0);
  for (std::size_t i = 0; i < tr.times.size(); ++i) tr.times[i] = 0.5 * double(i);
  std::vector<float> times(tr.times.begin(), tr.times.end());
  std::vector<glm::quat> out(times.size());
  engine().squadKeyframes(tr.times, tr.rotations, times, out);
  for (std::size_t i = 0; i < out.size(); ++i) {
    EXPECT_LE(rotationAngleBetween(toDouble(out[i]), tr.rotations[i]), kSquadBound) << "keyframe " << i;
  }
  const glm::dvec3 axis = glm::normalize(glm::dvec3(1, 2, -2));
  Track line;
  for (int i = 0; i < 6; ++i) {
    line.times.push_back(double(i));
    line.rotations.push_back(ref::fromAxisAngle<double>(axis, 0.7 * i));
  }
  std::vector<float> ts;
  for (int i = 0; i <= 500; ++i) ts.push_back(float(i) / 100.0f);
  std::vector<glm::quat> o(ts.size());
  engine().squadKeyframes(line.times, line.rotations, ts, o);
  for (std::size_t i = 0; i < ts.size(); ++i) {
    EXPECT_LE(rotationAngleBetween(toDouble(o[i]), ref::fromAxisAngle<double>(axis, 0.7 * double(ts[i]))), kSquadBound)
        << "t = " << ts[i];
  }
}

TEST_P(SquadKeyframes, ClampAndErrors) {
  const Track tr{{1.0, 2.0, 4.0},
                 {ref::quatFromXyzw<double>(0, 0, 0, 1), ref::fromAxisAngle<double>(glm::dvec3(1, 0, 0), 1.0),
                  ref::fromAxisAngle<double>(glm::dvec3(0, 1, 0), 2.0)}};
  const std::vector<float> times{0.5f, 5.0f};
  std::vector<glm::quat> out(times.size());
  EXPECT_THROW(engine().squadKeyframes(tr.times, tr.rotations, times, out), Error);
  EXPECT_THROW(engine().squadKeyframesAsync(tr.times, tr.rotations, times, out).wait(), Error);
  engine().squadKeyframes(tr.times, tr.rotations, times, out, {OutOfRange::Clamp, 0.0});
  EXPECT_LE(rotationAngleBetween(toDouble(out[0]), tr.rotations[0]), kSquadBound);
  EXPECT_LE(rotationAngleBetween(toDouble(out[1]), tr.rotations[2]), kSquadBound);
  std::vector<glm::quat> wrong(3);
  EXPECT_THROW(engine().squadKeyframes(tr.times, tr.rotations, times, wrong, {OutOfRange::Clamp, 0.0}), Error);
}

}  // namespace
}  // namespace vkrot::test
