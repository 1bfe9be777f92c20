// Axes, quaternions and matrices of any magnitude a double can hold, 1e-300 to 1e300 and
// subnormals: every place that normalises one (the double CPU reference, Pose, the Engine's
// uniform parameters) scales by the largest component first, so the rotation is the one the
// direction alone gives. Seeded property tests against the long-double oracle
// (tests/support/double_reference.hpp), and the Engine on every backend.
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "engine/uniforms.hpp"
#include "support/checks.hpp"
#include "support/double_reference.hpp"
#include "support/engines.hpp"
#include "support/gpu_environment.hpp"
#include "support/random_data.hpp"
#include "vkrot/engine.hpp"
#include "vkrot/error.hpp"
#include "vkrot/pose.hpp"
#include "vkrot/reference.hpp"

namespace vkrot::test {
namespace {

constexpr double kDblEps = DBL_EPSILON;
constexpr double kDenormMin = std::numeric_limits<double>::denorm_min();
constexpr double kPi = std::numbers::pi;
constexpr int kCases = 20000;
// Bounds against the long-double oracle, in units of DBL_EPSILON (measured maxima are printed).
constexpr double kUnitBound = 4;    // | |n| - 1 | of a normalised result
constexpr double kAngleBound = 8;   // sphere angle between a quaternion and the exact one, rad/eps
constexpr double kRotateBound = 16;  // |R p - exact| / |p| for double rotations

// A magnitude for case i: one case in eight subnormal (5e-324 .. 1e-308), the others
// log-uniform in 1e-300 .. 1e300.
double magnitude(RandomData& rnd, int i) {
  if (i % 8 == 7) return std::pow(10.0, rnd.uniform(-323.0, -308.0));
  return std::pow(10.0, rnd.uniform(-300.0, 300.0));
}

// |a - b| relative to |b|, with one subnormal step of slack (a subnormal result has only
// absolute precision), in eps.
double relError(double a, double b) {
  const double d = std::abs(a - b);
  return d <= kDenormMin ? 0.0 : (d - kDenormMin) / (kDblEps * std::abs(b));
}

glm::dquat scaledQuat(const glm::dquat& q, double s) {
  return ref::quatFromXyzw(q.x * s, q.y * s, q.z * s, q.w * s);
}

struct Worst {
  explicit Worst(const char* w) : what(w) {}
  const char* what;
  ErrorStats stats;
  void add(double e, int i) { stats.add(std::max(e, 0.0), std::size_t(i)); }
  void report(double bound) const {
    std::printf("[ measured ] %s: %s\n", what, stats.summary("eps").c_str());
    EXPECT_LE(stats.max, bound) << what << " (worst case " << stats.worst << ")";
  }
};

TEST(MagnitudeProperty, AxisAngle) {
  RandomData rnd(9001);
  Worst fromAxis{"fromAxisAngle<double> vs oracle, sphere angle"};
  Worst rodrigues{"rodriguesRotate<double> vs oracle, |error|/|p|"};
  Worst length{"safeLength vs oracle, relative"};
  Worst unit{"normalizeScaled: | |n| - 1 |"};
  Worst params{"engine::rodriguesParams axis vs oracle, in float eps"};
  for (int i = 0; i < kCases; ++i) {
    const double s = magnitude(rnd, i);
    const glm::dvec3 axis = rnd.direction() * s;
    if (axis == glm::dvec3(0.0)) continue;  // every component underflowed
    const double angle = rnd.uniform(-2 * kPi, 2 * kPi);
    const glm::dvec3 p = rnd.direction() * rnd.logUniform(1e-3, 1e3);
    const glm::dquat exact = axisAngleExact(axis, angle);
    fromAxis.add(rotationAngleBetween(ref::fromAxisAngle(axis, angle), exact) / kDblEps, i);
    const glm::dvec3 r = ref::rodriguesRotate(axis, angle, p);
    rodrigues.add(glm::length(r - rodriguesExact(axis, angle, p)) / glm::length(p) / kDblEps, i);
    length.add(relError(ref::safeLength(axis), lengthExact(axis)), i);
    const glm::dvec3 n = ref::normalizeScaled(axis);
    unit.add(std::abs(lengthExact(n) - 1) / kDblEps, i);
    const auto k = engine::rodriguesParams(axis, angle, "test: the");
    params.add(glm::length(glm::dvec3(k.k) - normalizedExact(axis)) / FLT_EPSILON, i);
  }
  fromAxis.report(kAngleBound);
  rodrigues.report(kRotateBound);
  length.report(2);
  unit.report(kUnitBound);
  params.report(1);
}

TEST(MagnitudeProperty, Quaternion) {
  RandomData rnd(9002);
  Worst normalized{"normalize<double> vs oracle, sphere angle"};
  Worst unit{"normalize<double>: | |q| - 1 |"};
  Worst norm{"norm<double> vs oracle, relative"};
  Worst rotate{"rotate<double> vs oracle, |error|/|p|"};
  Worst inverse{"inverse<double>: q inverse(q) vs identity"};
  Worst pose{"Pose::fromRotation(q).apply vs oracle, |error|/(|p| + |t|)"};
  Worst slerp{"slerp<double> vs oracle, sphere angle"};
  Worst uniform{"engine::unitQuaternion / rigidParams / deskewParams vs oracle, in float eps"};
  for (int i = 0; i < kCases; ++i) {
    const double s = magnitude(rnd, i);
    const glm::dquat u = toDouble(rnd.unitQuat());
    const glm::dquat q = scaledQuat(u, s);
    if (q == ref::quatFromXyzw(0.0, 0.0, 0.0, 0.0)) continue;
    const glm::vec3 pf = rnd.point(1e-3, 1e3);
    const glm::dvec3 p(pf);
    const glm::dquat n = ref::normalize(q);
    normalized.add(rotationAngleBetween(n, q) / kDblEps, i);
    unit.add(std::abs(lengthExact(n) - 1) / kDblEps, i);
    norm.add(relError(ref::norm(q), lengthExact(q)), i);
    rotate.add(glm::length(ref::rotate(q, p) - rigidExact(q, glm::dvec3(0.0), p)) / glm::length(p) / kDblEps, i);
    if (s >= 1e-300) {  // the inverse of a subnormal quaternion overflows
      const glm::dquat one = ref::multiply(q, ref::inverse(q));
      inverse.add(lengthExact(ref::quatFromXyzw(one.x, one.y, one.z, one.w - 1.0)) / kDblEps, i);
    }
    const glm::dvec3 t = rnd.direction() * 10.0;
    const Pose ps = Pose::fromRotation(q, t);
    pose.add(glm::length(ps.apply(p) - rigidExact(q, t, p)) / (glm::length(p) + glm::length(t)) / kDblEps, i);
    const glm::dquat q1 = scaledQuat(toDouble(rnd.unitQuat()), magnitude(rnd, i));
    if (q1 != ref::quatFromXyzw(0.0, 0.0, 0.0, 0.0)) {
      const double tau = rnd.uniform(0, 1);
      slerp.add(rotationAngleBetween(ref::slerp(q, q1, tau), slerpExact(q, q1, tau, true)) / kDblEps, i);
      const Pose end{q1, t};
      const auto d = engine::deskewParams(Pose{q, glm::dvec3(0.0)}, end, "test");
      uniform.add(rotationAngleBetween(toDouble(d.arc.a), q) / FLT_EPSILON, i);
    }
    const auto r = engine::rigidParams(Pose{q, t}, "test: the pose's");
    uniform.add(rotationAngleBetween(toDouble(r.q), q) / FLT_EPSILON, i);
    const glm::quat f(static_cast<float>(u.w), static_cast<float>(u.x), static_cast<float>(u.y),
                      static_cast<float>(u.z));
    const float fs = static_cast<float>(std::pow(10.0, rnd.uniform(-44, 38)));  // float range, subnormals too
    const glm::quat fq = ref::quatFromXyzw(f.x * fs, f.y * fs, f.z * fs, f.w * fs);
    if (fq != ref::quatFromXyzw(0.0f, 0.0f, 0.0f, 0.0f)) {
      uniform.add(rotationAngleBetween(toDouble(engine::unitQuaternion(fq, "test")), toDouble(fq)) / FLT_EPSILON, i);
    }
  }
  normalized.report(kAngleBound);
  unit.report(kUnitBound);
  norm.report(2);
  rotate.report(kRotateBound);
  inverse.report(kUnitBound);
  pose.report(kRotateBound);
  slerp.report(64);  // double slerp: atan2 and sinc in double, DBL_EPSILON-level angle error
  uniform.report(1);
}

TEST(MagnitudeProperty, SubnormalQuaternionIsARotation) {
  // (w = 4e-320, 0, 0, 0) is the identity; (0, 0, 0, 4e-320) a half turn about z.
  const glm::dquat tiny = ref::quatFromWxyz(4e-320, 0.0, 0.0, 0.0);
  EXPECT_EQ(ref::normalize(tiny), ref::quatFromWxyz(1.0, 0.0, 0.0, 0.0));
  const Pose about = Pose::aboutCenter(tiny, glm::dvec3(1, 2, 3));
  EXPECT_EQ(about.apply(glm::dvec3(4, 5, 6)), glm::dvec3(4, 5, 6));
  const Pose half = Pose::fromRotation(ref::quatFromWxyz(0.0, 0.0, 0.0, 4e-320));
  EXPECT_LE(glm::length(half.apply(glm::dvec3(1, 0, 0)) - glm::dvec3(-1, 0, 0)), 2 * kDblEps);
  const glm::dquat mixed = ref::quatFromWxyz(3e-320, 0.0, 0.0, 4e-320);
  EXPECT_LE(rotationAngleBetween(ref::normalize(mixed), ref::quatFromWxyz(0.6, 0.0, 0.0, 0.8)), 1e-3)
      << "subnormal inputs carry few digits; the direction must still be right";
}

TEST(MagnitudeProperty, Matrix) {
  RandomData rnd(9003);
  Worst fromMatrix{"fromMatrix<double>(s R) vs R's quaternion, sphere angle"};
  Worst action{"fromMatrix<double>(s R) action vs oracle M p / rms(M), |error|/|p|"};
  for (int i = 0; i < kCases; ++i) {
    const double s = magnitude(rnd, i);
    const glm::dquat u = toDouble(rnd.unitQuat());
    double m[9];
    ref::Mat3<double> mat;  // glm: [column][row]
    for (int col = 0; col < 3; ++col) {
      glm::dvec3 e(0.0);
      e[col] = 1;
      const glm::dvec3 c = rigidExact(u, glm::dvec3(0.0), e);
      for (int row = 0; row < 3; ++row) {
        m[3 * row + col] = c[row] * s;
        mat[col][row] = c[row] * s;
      }
    }
    const glm::dquat r = ref::fromMatrix(mat);
    if (s >= 1e-300) {  // a subnormal matrix keeps too few digits for an eps-level bound
      fromMatrix.add(rotationAngleBetween(r, u) / kDblEps, i);
      const glm::dvec3 p = rnd.direction() * rnd.logUniform(1e-3, 1e3);
      action.add(glm::length(ref::rotate(r, p) - scaledMatrixActionExact(m, p)) / glm::length(p) / kDblEps, i);
    } else {  // elements with absolute precision denorm_min: relative precision denorm_min / s
      EXPECT_LE(rotationAngleBetween(r, u), 4 * kDenormMin / s + 8 * kDblEps)
          << "subnormal matrix, case " << i;
    }
    // Pose::fromMatrix reads only rotations: a scaled one is refused, naming its true scale.
    if (std::abs(s - 1) > 1e-6) {
      try {
        (void)Pose::fromMatrix(m);
        ADD_FAILURE() << "scale " << s << " accepted";
      } catch (const Error& e) {
        // Any column may be the worst; the message names its length.
        const std::string text = e.what();
        bool named = false;
        for (int c = 0; c < 3; ++c) {
          char len[48];
          std::snprintf(len, sizeof len, "has length %.3g",
                        lengthExact(glm::dvec3(m[c], m[3 + c], m[6 + c])));
          named = named || text.find(len) != std::string::npos;
        }
        EXPECT_TRUE(named) << "scale " << s << ": " << text;
      }
    }
  }
  fromMatrix.report(kAngleBound);
  action.report(kRotateBound);
}

// ---------------------------------------------------------------- the Engine on every backend

class MagnitudeEngine : public BackendTest {};

INSTANTIATE_TEST_SUITE_P(Backends, MagnitudeEngine,
                         ::testing::Values(Backend::Vulkan, Backend::CpuFast, Backend::Cpu),
                         backendName);

std::string str(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// Each result within 8 eps |p| of `exact`, and within 16 eps |p| of the unit-axis result.
void expectSameRotation(const std::string& label, const std::vector<glm::vec3>& in,
                        const std::vector<glm::vec3>& got, const std::vector<glm::vec3>& unitResult,
                        const std::function<glm::dvec3(std::size_t)>& exact) {
  ErrorStats stats;
  std::size_t failures = 0;
  for (std::size_t i = 0; i < in.size(); ++i) {
    const double scale = glm::length(glm::dvec3(in[i])) * FLT_EPSILON;
    const double e = glm::length(glm::dvec3(got[i]) - exact(i)) / scale;
    const double d = glm::length(glm::dvec3(got[i]) - glm::dvec3(unitResult[i])) / scale;
    stats.add(e, i);
    if (!(e <= kRotateBoundEps && d <= 2 * kRotateBoundEps) && failures++ < 5) {
      ADD_FAILURE() << label << " point " << i << ": error " << e << " eps|p|, " << d
                    << " eps|p| from the unit-axis result";
    }
  }
  std::printf("[ measured ] %s: %s\n", label.c_str(), stats.summary("eps*|p|").c_str());
}

TEST_P(MagnitudeEngine, AxisAngleOfAnyLength) {
  RandomData rnd(9101);
  const auto in = randomPoints<glm::vec3>(rnd, 3003);
  const glm::dvec3 unitAxis = rnd.direction();
  const double angle = 0.5235987755982988;  // 30 degrees
  std::vector<glm::vec3> unitResult(in.size());
  engine().rotateAxisAngle(unitAxis, angle, in, unitResult);
  for (double s : {1e200, 1e-200, 1e300, 1e-300, 1e-310, 1e154, 1e-160}) {
    const glm::dvec3 axis = unitAxis * s;
    std::vector<glm::vec3> out(in.size());
    engine().rotateAxisAngle(axis, angle, in, out);
    expectSameRotation("rotateAxisAngle, axis x " + str(s), in, out, unitResult,
                       [&](std::size_t i) { return rodriguesExact(unitAxis, angle, in[i]); });
  }
}

TEST_P(MagnitudeEngine, QuaternionAndPoseOfAnyNorm) {
  RandomData rnd(9102);
  const auto in = randomPoints<glm::vec3>(rnd, 3003);
  const glm::quat u = rnd.unitQuat();
  std::vector<glm::vec3> unitResult(in.size());
  engine().rotate(u, in, unitResult);
  const auto exact = [&](std::size_t i) { return rotateExact(u, in[i]); };
  for (float s : {1e-30f, 1e30f, 1e38f}) {
    std::vector<glm::vec3> out(in.size());
    engine().rotate(ref::quatFromXyzw(u.x * s, u.y * s, u.z * s, u.w * s), in, out);
    expectSameRotation("rotate, quaternion x " + str(s), in, out, unitResult, exact);
  }
  {  // subnormal float components, exact: (3, 0, 0, 4) 2^-140 is (0.6, 0, 0, 0.8) scaled
    const glm::quat unit = q(0.6f, 0, 0, 0.8f), tiny = q(std::ldexp(3.0f, -140), 0, 0, std::ldexp(4.0f, -140));
    std::vector<glm::vec3> unitOut(in.size()), out(in.size());
    engine().rotate(unit, in, unitOut);
    engine().rotate(tiny, in, out);
    expectSameRotation("rotate, quaternion (3, 0, 0, 4) 2^-140", in, out, unitOut,
                       [&](std::size_t i) { return rotateExact(q(3, 0, 0, 4), in[i]); });
  }
  // A Pose holding a non-unit double rotation (aggregate-initialised, not normalised).
  for (double s : {1e200, 1e-200, 1e300, 1e-300}) {
    std::vector<glm::vec3> out(in.size());
    engine().transform(Pose{scaledQuat(toDouble(u), s), glm::dvec3(0.0)}, in, out);
    expectSameRotation("transform, rotation x " + str(s), in, out, unitResult, exact);
    std::vector<float> tau(in.size(), 0.0f);
    engine().transformInterpolated(Pose{scaledQuat(toDouble(u), s), glm::dvec3(0.0)},
                                   Pose{scaledQuat(toDouble(u), 1 / std::max(s, 1e-300)), glm::dvec3(0.0)},
                                   tau, in, out);
    expectSameRotation("transformInterpolated, rotations x " + str(s), in, out, unitResult, exact);
  }
  // A subnormal one: a half turn about z, exact at any scale.
  const glm::quat half = q(0, 0, 0, 1);
  std::vector<glm::vec3> halfResult(in.size()), out(in.size());
  engine().rotate(half, in, halfResult);
  engine().transform(Pose{ref::quatFromWxyz(0.0, 0.0, 0.0, 4e-320), glm::dvec3(0.0)}, in, out);
  expectSameRotation("transform, half turn of norm 4e-320", in, out, halfResult,
                     [&](std::size_t i) { return rotateExact(half, in[i]); });
}

}  // namespace
}  // namespace vkrot::test
