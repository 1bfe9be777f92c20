// De-skew along K keyframe poses with the rotation spline (Engine::transformInterpolated with
// KeyframeOptions::rotation = KeyframeRotation::Spline: deskew_keyframes.comp with
// kFlagDeskewSpline, ref::deskewSpline) on every backend, against the long-double spline oracle
// (tests/support/spline_oracle.hpp) with the translation linear on the segment, and against the
// Cpu reference. Bound (engine.hpp; bounds.hpp kDeskewSplineRotation), eps = FLT_EPSILON:
//   (4e-6 + 8.5 eps) |p| + 1.5 eps |T_s| + 2 eps |dT_s|   (rotateOnly: (4e-6 + 8 eps) |p|)
// the spline's sphere-angle bound 2e-6 rad as a 3-D rotation (4e-6 |p|) plus the rotate and
// translate terms of the slerp form. The measured maximum is printed as a fraction of it.
#include <algorithm>
#include <cfloat>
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
#include "support/spline_oracle.hpp"
#include "vkrot/bounds.hpp"
#include "vkrot/double_points.hpp"
#include "vkrot/engine.hpp"
#include "vkrot/reference_spline.hpp"

namespace vkrot::test {
namespace {

constexpr KeyframeOptions kSpline{OutOfRange::Error, 0.0, KeyframeRotation::Spline};
constexpr KeyframeOptions kSplineClamp{OutOfRange::Clamp, 0.0, KeyframeRotation::Spline};

struct PoseTrack {
  std::vector<double> times;
  std::vector<Pose> poses;
  std::vector<glm::dquat> rotations;
  std::vector<glm::dvec3> translations;
};

// K poses over [0, span] s with uneven gaps: rotation steps up to maxStep rad about random
// axes (a curved path), translations of up to `metres` per step from `start`.
PoseTrack randomTrack(RandomData& rng, std::size_t k, double maxStep, double metres, double span = 0.1,
                      const glm::dvec3& start = glm::dvec3(0.0)) {
  PoseTrack tr;
  glm::dquat q = glm::normalize(ref::quatFromWxyz(0.8, -0.2, 0.4, 0.1));
  glm::dvec3 t = start + rng.direction() * metres;
  double time = 0.0;
  for (std::size_t i = 0; i < k; ++i) {
    tr.times.push_back(time);
    tr.rotations.push_back(q);
    tr.translations.push_back(t);
    tr.poses.push_back(Pose::fromRotation(q, t));
    time += rng.uniform(0.5, 1.5) * span / double(k);
    q = glm::normalize(ref::fromAxisAngle<double>(rng.direction(), rng.uniform(0.2, 1.0) * maxStep) * q);
    t += rng.direction() * rng.uniform(0, metres);
  }
  return tr;
}

// The exact spline de-skew of p at time t (long double spline, then the rotation and the
// translation linear on the spline's segment: the largest i <= K - 2 with t_i <= t).
glm::dvec3 splineDeskewExact(const SplineOracle& oracle, const PoseTrack& tr, long double t, const glm::dvec3& p,
                             bool rotateOnly) {
  using detail::Real;
  const std::size_t k = tr.times.size();
  t = std::min<Real>(std::max<Real>(t, tr.times.front()), tr.times.back());
  std::size_t i = 0;
  while (i + 2 < k && Real(tr.times[i + 1]) <= t) ++i;
  const Real u = (t - Real(tr.times[i])) / (Real(tr.times[i + 1]) - Real(tr.times[i]));
  const Real v[3] = {p.x, p.y, p.z};
  Real o[3];
  detail::rotateByMatrix(detail::widen(oracle.at(t).rotation), v, o);
  glm::dvec3 out;
  for (int c = 0; c < 3; ++c) {
    const Real a = tr.translations[i][c], b = tr.translations[i + 1][c];
    out[c] = static_cast<double>(o[c] + (rotateOnly ? Real(0) : a + u * (b - a)));
  }
  return out;
}

double largestTranslation(const PoseTrack& tr, bool step) {
  double m = 0;
  for (std::size_t s = 0; s + 1 < tr.translations.size(); ++s) {
    m = std::max(m, glm::length(step ? tr.translations[s + 1] - tr.translations[s] : tr.translations[s]));
  }
  return m;
}

double splineBound(const PoseTrack& tr, const glm::dvec3& p, bool rotateOnly) {
  return (bounds::kDeskewSplineRotation + (rotateOnly ? 8.0 : 8.5) * kEps) * glm::length(p) +
         (rotateOnly ? 0.0 : 1.5 * kEps * largestTranslation(tr, false) + 2 * kEps * largestTranslation(tr, true));
}

class DeskewSpline : public BackendTest {
 protected:
  std::size_t batch() const { return GetParam() == Backend::Cpu ? std::size_t(1) << 15 : std::size_t(1) << 18; }
  std::string label(const std::string& what) const { return std::string(toString(GetParam())) + " " + what; }

  // Random points at random (unsorted) times in the key range, the key times themselves and
  // the two ends first.
  template <class P>
  static void pointsAndTimes(RandomData& rng, const PoseTrack& tr, std::size_t n, std::vector<P>& pts,
                             std::vector<float>& times) {
    pts.resize(n);
    times.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const glm::vec3 p = rng.point(1e-2, 1e2);
      if constexpr (sizeof(P) == sizeof(glm::vec4)) {
        pts[i] = glm::vec4(p, float(i));
      } else {
        pts[i] = p;
      }
      const double t = i < tr.times.size() ? tr.times[i] : rng.uniform(tr.times.front(), tr.times.back());
      times[i] = std::clamp(static_cast<float>(t), static_cast<float>(tr.times.front()),
                            static_cast<float>(tr.times.back()));
      if (double(times[i]) < tr.times.front()) times[i] = std::nextafter(times[i], 1.0f);
      if (double(times[i]) > tr.times.back()) times[i] = std::nextafter(times[i], 0.0f);
    }
  }

  template <class P>
  void check(const std::string& what, const PoseTrack& tr, const std::vector<P>& pts, const std::vector<float>& times,
             bool rotateOnly) {
    const SplineOracle oracle(tr.times, tr.rotations);
    std::vector<P> out(pts.size()), ref(pts.size()), inPlace = pts;
    engine().transformInterpolated(tr.times, tr.poses, times, pts, out, kSpline, rotateOnly);
    cpuEngine().transformInterpolated(tr.times, tr.poses, times, pts, ref, kSpline, rotateOnly);
    engine().transformInterpolated(tr.times, tr.poses, times, std::span<P>(inPlace), kSpline, rotateOnly);
    EXPECT_EQ(0, std::memcmp(inPlace.data(), out.data(), out.size() * sizeof(P))) << label(what) << ": in place differs";
    double worst = 0, worstRef = 0;
    std::size_t failures = 0;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const glm::dvec3 p = xyz(pts[i]);
      const glm::dvec3 exact = splineDeskewExact(oracle, tr, times[i], p, rotateOnly);
      const double bound = splineBound(tr, p, rotateOnly);
      const double e = glm::length(xyz(out[i]) - exact), er = glm::length(xyz(ref[i]) - exact);
      worst = std::max(worst, e / bound);
      worstRef = std::max(worstRef, er / bound);
      if (!(e <= bound && er <= bound) && failures++ < 5) {
        ADD_FAILURE() << label(what) << " point " << i << " at t " << times[i] << ": error " << e << " (Cpu "
                      << er << ") > bound " << bound;
      }
      if constexpr (sizeof(P) == sizeof(glm::vec4)) {
        if (std::memcmp(&out[i].w, &pts[i].w, 4) != 0 && failures++ < 5) ADD_FAILURE() << "w not copied at " << i;
      }
    }
    std::printf("[ measured ] %s: %zu points, %zu poses, max error %.3g of the bound (Cpu reference %.3g)\n",
                label(what).c_str(), pts.size(), tr.times.size(), worst, worstRef);
    EXPECT_EQ(failures, 0u) << label(what);
  }
};

INSTANTIATE_TEST_SUITE_P(Backends, DeskewSpline, ::testing::Values(Backend::Vulkan, Backend::CpuFast, Backend::Cpu),
                         backendName);

TEST_P(DeskewSpline, ThirtyTwoPosesUnsortedTimesWithinTheBound) {
  RandomData rng(41);
  const PoseTrack tr = randomTrack(rng, 32, 0.3, 0.2);
  std::vector<glm::vec3> pts;
  std::vector<glm::vec4> pts4;
  std::vector<float> times, times4;
  pointsAndTimes(rng, tr, batch(), pts, times);
  pointsAndTimes(rng, tr, batch() / 4, pts4, times4);
  check("32 poses, vec3", tr, pts, times, false);
  check("32 poses, vec3, rotateOnly", tr, pts, times, true);
  check("32 poses, vec4", tr, pts4, times4, false);
}

TEST_P(DeskewSpline, LargeStepsWithinTheBound) {
  RandomData rng(42);
  const PoseTrack tr = randomTrack(rng, 12, 2.0, 1.0, 1.0);  // segments turning up to 2 rad
  std::vector<glm::vec3> pts;
  std::vector<float> times;
  pointsAndTimes(rng, tr, batch() / 4, pts, times);
  check("12 poses, steps to 2 rad", tr, pts, times, false);
}

TEST_P(DeskewSpline, TwoPosesIsTheConstantRateRotation) {
  // K = 2: the spline's rates are rotvec / dt at both ends, so it is the slerp.
  RandomData rng(43);
  const PoseTrack tr = randomTrack(rng, 2, 0.8, 2.0);
  std::vector<glm::vec3> pts, a, b;
  std::vector<float> times;
  pointsAndTimes(rng, tr, 4099, pts, times);
  check("2 poses", tr, pts, times, false);
  a.resize(pts.size());
  b.resize(pts.size());
  engine().transformInterpolated(tr.times, tr.poses, times, pts, a, kSpline);
  engine().transformInterpolated(tr.times, tr.poses, times, pts, b);  // slerp
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const glm::dvec3 p(pts[i]);
    const double slerpBound = (bounds::kDeskewRotation + 8.5 * kEps) * glm::length(p) +
                              1.5 * kEps * largestTranslation(tr, false) + 2 * kEps * largestTranslation(tr, true);
    ASSERT_LE(glm::length(glm::dvec3(a[i]) - glm::dvec3(b[i])), splineBound(tr, p, false) + slerpBound) << i;
  }
}

// The spline de-skew's rotation is Engine::rotationSpline's at the same time, applied to the
// point: bit for bit on the Cpu reference (one code path), within the rotate bound elsewhere.
TEST_P(DeskewSpline, EqualsRotationSplineAppliedToThePoint) {
  RandomData rng(44);
  const PoseTrack tr = randomTrack(rng, 32, 0.3, 0.2);
  std::vector<glm::vec3> pts, out;
  std::vector<float> times;
  pointsAndTimes(rng, tr, 20000, pts, times);
  out.resize(pts.size());
  std::vector<glm::quat> q(pts.size());
  engine().rotationSpline(tr.times, tr.rotations, times, SplineOutputs{q, {}, {}});
  engine().transformInterpolated(tr.times, tr.poses, times, pts, out, kSpline, /*rotateOnly=*/true);
  double worst = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const glm::vec3 expected = ref::rotateUnit(q[i], pts[i]);
    if (GetParam() == Backend::Cpu) {
      ASSERT_EQ(0, std::memcmp(&expected, &out[i], sizeof expected)) << "point " << i;
    }
    const double e = glm::length(glm::dvec3(out[i]) - glm::dvec3(expected)) / (kEps * glm::length(glm::dvec3(pts[i])));
    worst = std::max(worst, e);
    ASSERT_LE(e, 2 * bounds::kRotateEps) << "point " << i;
  }
  std::printf("[ measured ] %s: de-skew vs rotationSpline applied: max %.3g eps |p|\n", toString(GetParam()), worst);
}

// Where the path curves, the spline and the slerp differ far beyond both bounds between the
// poses and agree at the poses; along a constant-rate rotation about a fixed axis they agree.
TEST_P(DeskewSpline, DiffersFromSlerpOnACurvedPathOnly) {
  const std::size_t k = 8;
  PoseTrack curved, uniform;
  for (std::size_t i = 0; i < k; ++i) {
    const double t = double(i) / double(k - 1);
    // The angle grows as t^2 about an axis that turns: angular velocity and axis change.
    const glm::dvec3 axis = glm::normalize(glm::dvec3(std::cos(2 * t), std::sin(2 * t), 0.5));
    const glm::dquat qc = ref::fromAxisAngle<double>(axis, 1.5 * t * t);
    const glm::dquat qu = ref::fromAxisAngle<double>(glm::dvec3(0.3, -0.4, 0.866), 0.6 * t);
    const glm::dvec3 tr(t, 2 * t, -t);
    for (auto* track : {&curved, &uniform}) {
      const glm::dquat& q = track == &curved ? qc : qu;
      track->times.push_back(t);
      track->rotations.push_back(q);
      track->translations.push_back(tr);
      track->poses.push_back(Pose::fromRotation(q, tr));
    }
  }
  const glm::vec3 p(3.0f, -4.0f, 12.0f);  // |p| = 13
  std::vector<float> mid, keys;
  for (std::size_t i = 0; i + 1 < k; ++i) mid.push_back(static_cast<float>((curved.times[i] + curved.times[i + 1]) / 2));
  for (const double t : curved.times) keys.push_back(static_cast<float>(t));
  const double both = splineBound(curved, glm::dvec3(p), false) + (bounds::kDeskewRotation + 8.5 * kEps) * 13.0 +
                      1.5 * kEps * largestTranslation(curved, false) + 2 * kEps * largestTranslation(curved, true);
  auto gap = [&](const PoseTrack& tr, const std::vector<float>& times) {
    std::vector<glm::vec3> pts(times.size(), p), a(times.size()), b(times.size());
    engine().transformInterpolated(tr.times, tr.poses, times, pts, a, kSpline);
    engine().transformInterpolated(tr.times, tr.poses, times, pts, b);
    double m = 0;
    for (std::size_t i = 0; i < times.size(); ++i) m = std::max(m, glm::length(glm::dvec3(a[i]) - glm::dvec3(b[i])));
    return m;
  };
  const double curvedMid = gap(curved, mid), curvedKeys = gap(curved, keys), uniformMid = gap(uniform, mid);
  std::printf("[ measured ] %s: spline - slerp on a curved path: %.3g m between poses, %.3g m at them; "
              "constant rate: %.3g m (both bounds: %.3g m)\n",
              toString(GetParam()), curvedMid, curvedKeys, uniformMid, both);
  EXPECT_GT(curvedMid, 1000 * both);
  EXPECT_LE(curvedKeys, both);
  EXPECT_LE(uniformMid, both);
}

TEST_P(DeskewSpline, OutOfRangeNamesThePointOrClamps) {
  RandomData rng(45);
  const PoseTrack tr = randomTrack(rng, 5, 0.3, 1.0);
  std::vector<glm::vec3> pts(10, glm::vec3(1, 2, 3)), out(10);
  std::vector<float> times(10, float(tr.times[1]));
  times[7] = float(tr.times.back()) + 1.0f;
  times[8] = float(tr.times.front()) - 1.0f;
  try {
    engine().transformInterpolated(tr.times, tr.poses, times, pts, out, kSpline);
    ADD_FAILURE() << "a time past the last pose was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::InvalidArgument);
    EXPECT_NE(std::string(e.what()).find("query time 7"), std::string::npos) << e.what();
  }
  EXPECT_THROW(engine().transformInterpolatedAsync(tr.times, tr.poses, times, pts, out, kSpline).wait(), Error);
  engine().transformInterpolatedAsync(tr.times, tr.poses, times, pts, out, kSplineClamp).wait();
  EXPECT_LE(glm::length(glm::dvec3(out[7]) - tr.poses.back().apply(glm::dvec3(1, 2, 3))), 1e-5);
  EXPECT_LE(glm::length(glm::dvec3(out[8]) - tr.poses.front().apply(glm::dvec3(1, 2, 3))), 1e-5);
  // A solve that diverges (turns near pi between gaps in a ratio of 100, as traj_spline_test's
  // DivergentSolveIsRefused) is refused as rotationSpline refuses it; the slerp form takes it.
  std::vector<double> badTimes;
  std::vector<Pose> badPoses;
  std::vector<glm::dquat> badRotations;
  for (int i = 0; i < 12; ++i) {
    badTimes.push_back(i == 0 ? 0.0 : badTimes.back() + (i % 2 ? 1.0 : 0.01));
    badRotations.push_back(ref::fromAxisAngle<double>(glm::normalize(glm::dvec3(1, i % 3, 2)), 3.0 * i));
    badPoses.push_back(Pose::fromRotation(badRotations.back(), glm::dvec3(0.0)));
  }
  ASSERT_FALSE(ref::solveRotationSpline(badTimes, badRotations).converged);
  const std::vector<float> one{0.5f};
  std::vector<glm::vec3> p1(1, glm::vec3(1, 2, 3)), o1(1);
  try {
    engine().transformInterpolated(badTimes, badPoses, one, p1, o1, kSpline);
    ADD_FAILURE() << "a divergent spline solve was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::InvalidArgument);
    EXPECT_NE(std::string(e.what()).find("did not converge"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(engine().transformInterpolated(badTimes, badPoses, one, p1, o1));
}

// transformInterpolatedDoublePoints with the spline: points near 5.5e6 m through the float
// kernel, R(t) o + T(t) on the host in double (ref::rotationSplineAt). Bound per point: the
// device's (4e-6 + 8 eps) |r| + eps/2 |r| for r = p - o, |r| <= min(|p| / 2, h) (h the
// cluster's half-diagonal), plus 8 DBL_EPSILON (|p| + |T| + |p'|) for the host.
TEST_P(DeskewSpline, DoublePointsFarFromTheOrigin) {
  RandomData rng(46);
  const PoseTrack tr = randomTrack(rng, 24, 0.3, 0.2, 0.1, glm::dvec3(4.1e6, -3.7e6, 512.25));
  const SplineOracle oracle(tr.times, tr.rotations);
  const double radius = 20;
  const glm::dvec3 centre(4.1e6 + 30, -3.7e6 - 10, 500);
  std::vector<glm::dvec3> in(20000), out(in.size());
  std::vector<float> times(in.size());
  for (std::size_t i = 0; i < in.size(); ++i) {
    in[i] = centre + glm::dvec3(rng.uniform(-radius, radius), rng.uniform(-radius, radius), rng.uniform(-radius, radius));
    times[i] = static_cast<float>(i < 2 ? tr.times[i == 0 ? 0 : tr.times.size() - 1] : rng.uniform(0, tr.times.back()));
  }
  transformInterpolatedDoublePoints(engine(), tr.times, tr.poses, times, in, out, kSplineClamp);
  const double h = std::sqrt(3.0) * radius;
  double worst = 0, worstUse = 0;
  for (std::size_t i = 0; i < in.size(); ++i) {
    const glm::dvec3 exact = splineDeskewExact(oracle, tr, times[i], in[i], false);
    const double e = glm::length(out[i] - exact);
    const double r = std::min(0.5 * glm::length(in[i]), h);
    const double bound = (bounds::kDeskewSplineRotation + 8.5 * kEps) * r +
                         8 * DBL_EPSILON * (1.5 * glm::length(in[i]) + largestTranslation(tr, false) + glm::length(exact));
    ASSERT_LE(e, bound) << "point " << i;
    worst = std::max(worst, e);
    worstUse = std::max(worstUse, e / bound);
  }
  std::printf("[ measured ] %s: spline, 24 poses at 5.5e6 m, %zu double points: max error %.3g m, %.3g of the bound\n",
              toString(GetParam()), in.size(), worst, worstUse);
  EXPECT_LT(worst, 1e-3);
}

// The host's double spline alone (ref::rotationSplineAt) against the long-double oracle.
TEST(RotationSplineAt, AgreesWithTheLongDoubleOracle) {
  RandomData rng(47);
  const PoseTrack tr = randomTrack(rng, 17, 1.0, 0.0, 1.0);
  const SplineOracle oracle(tr.times, tr.rotations);
  const ref::RotationSplineSolution sol = ref::solveRotationSpline(tr.times, tr.rotations);
  double worst = 0;
  for (int i = 0; i < 100000; ++i) {
    const double t = i < 17 ? tr.times[static_cast<std::size_t>(i)] : rng.uniform(-0.01, tr.times.back() + 0.01);
    const double a = rotationAngleBetween(ref::rotationSplineAt(tr.times, sol, t), oracle.at(t).rotation);
    worst = std::max(worst, a);
  }
  std::printf("[ measured ] rotationSplineAt: max angle to the oracle %.3g rad\n", worst);
  EXPECT_LE(worst, 1e-12);
}

}  // namespace
}  // namespace vkrot::test
