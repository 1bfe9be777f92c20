// The CPU reference (vkrot::ref) against independent long-double formulas
// (support/double_reference.hpp) and against GLM, over millions of seeded random cases, plus the
// edge cases of the numerics policy in DESIGN.md. Each accuracy test prints one "[ measured ]"
// line with the maximum and mean error it saw.
#define GLM_ENABLE_EXPERIMENTAL

#include "vkrot/reference.hpp"

#include <algorithm>
#include <array>
#include <cfloat>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <iostream>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/gtx/euler_angles.hpp>
#include <gtest/gtest.h>

#include "support/double_reference.hpp"

namespace {

namespace ref = vkrot::ref;
using vkrot::test::ErrorStats;

using Rng = std::mt19937_64;
constexpr double kPi = std::numbers::pi;
constexpr double kEpsF = FLT_EPSILON;
constexpr double kEpsD = DBL_EPSILON;
constexpr float kNanF = std::numeric_limits<float>::quiet_NaN();
constexpr float kInfF = std::numeric_limits<float>::infinity();

void report(const std::string& what, const ErrorStats& stats, const char* unit) {
  std::cout << "[ measured ] " << what << ": " << stats.summary(unit) << std::endl;
}

double uniform(Rng& rng, double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); }
double logUniform(Rng& rng, double lo, double hi) {
  return std::exp(uniform(rng, std::log(lo), std::log(hi)));
}

glm::dquat toDouble(const glm::quat& q) { return ref::quatFromXyzw<double>(q.x, q.y, q.z, q.w); }
glm::quat toFloat(const glm::dquat& q) {
  return ref::quatFromXyzw(static_cast<float>(q.x), static_cast<float>(q.y), static_cast<float>(q.z),
                           static_cast<float>(q.w));
}
glm::dquat scaledBy(const glm::dquat& q, double s) {
  return ref::quatFromXyzw(q.x * s, q.y * s, q.z * s, q.w * s);
}
double length4(const glm::dquat& q) { return std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w); }
double length4(const glm::quat& q) { return length4(toDouble(q)); }

glm::dvec3 randomDirection(Rng& rng) {
  std::normal_distribution<double> g;
  for (;;) {
    const glm::dvec3 v(g(rng), g(rng), g(rng));
    const double n = glm::length(v);
    if (n > 1e-3) return v / n;
  }
}
glm::dquat randomUnit(Rng& rng) {
  std::normal_distribution<double> g;
  for (;;) {
    const glm::dquat q = ref::quatFromXyzw(g(rng), g(rng), g(rng), g(rng));
    const double n = length4(q);
    if (n > 1e-3) return scaledBy(q, 1.0 / n);
  }
}
// A random rotation as a float quaternion of norm log-uniform in [lo, hi].
glm::quat randomQuat(Rng& rng, double lo = 1e-3, double hi = 1e3) {
  return toFloat(scaledBy(randomUnit(rng), logUniform(rng, lo, hi)));
}
glm::vec3 randomPoint(Rng& rng) {
  const double s = logUniform(rng, 1e-3, 1e4);
  return glm::vec3(uniform(rng, -s, s), uniform(rng, -s, s), uniform(rng, -s, s));
}
// (n sin(theta), cos(theta)): a rotation by 2 theta about the unit axis n.
glm::dquat halfAngleQuat(const glm::dvec3& n, double theta) {
  const double s = std::sin(theta);
  return ref::quatFromXyzw(n.x * s, n.y * s, n.z * s, std::cos(theta));
}

double lengthD(const glm::vec3& p) { return glm::length(glm::dvec3(p)); }
// |got - want| in units of eps |p|.
double pointError(const glm::dvec3& got, const glm::dvec3& want, double scale, double eps) {
  return glm::length(got - want) / (eps * scale);
}

template <class Q> bool allFinite(const Q& q) {
  for (int i = 0; i < q.length(); ++i)
    if (!std::isfinite(q[i])) return false;
  return true;
}

// rotationAngleBetween (the angle on the quaternion sphere, half the 3-D rotation angle) of a
// float result against a double reference.
double angleBetween(const glm::quat& a, const glm::dquat& b) {
  return vkrot::test::rotationAngleBetween(toDouble(a), b);
}

std::vector<ref::EulerSequence> allSequences() {
  static const char* const kNames[] = {"xyz", "xzy", "yxz", "yzx", "zxy", "zyx",
                                       "xyx", "xzx", "yxy", "yzy", "zxz", "zyz"};
  std::vector<ref::EulerSequence> out;
  for (bool intrinsic : {true, false}) {
    for (const char* name : kNames) {
      ref::EulerSequence seq;
      EXPECT_TRUE(ref::parseEulerSequence(name, intrinsic, seq)) << name;
      out.push_back(seq);
    }
  }
  return out;
}
bool isProper(const ref::EulerSequence& seq) { return seq.axes[0] == seq.axes[2]; }

// ---------------------------------------------------------------------------------------------
// Conventions

TEST(Conventions, QuaternionStorageIsXyzw) {
  static_assert(sizeof(glm::quat) == 4 * sizeof(float));
  const glm::quat q = ref::quatFromXyzw(1.0f, 2.0f, 3.0f, 4.0f);
  float raw[4];
  std::memcpy(raw, &q, sizeof raw);
  EXPECT_EQ(raw[0], 1.0f);
  EXPECT_EQ(raw[1], 2.0f);
  EXPECT_EQ(raw[2], 3.0f);
  EXPECT_EQ(raw[3], 4.0f);
}

TEST(Conventions, FactoriesNameTheirOrder) {
  const glm::dquat a = ref::quatFromWxyz(4.0, 1.0, 2.0, 3.0);
  const glm::dquat b = ref::quatFromXyzw(1.0, 2.0, 3.0, 4.0);
  EXPECT_EQ(a.x, 1.0);
  EXPECT_EQ(a.y, 2.0);
  EXPECT_EQ(a.z, 3.0);
  EXPECT_EQ(a.w, 4.0);
  EXPECT_TRUE(a == b);
}

TEST(Conventions, RightHandedCounterClockwise) {
  // +90 degrees about z takes x to y; multiply(a, b) applies b first.
  const glm::dquat rz = ref::fromAxisAngle(glm::dvec3(0, 0, 1), kPi / 2);
  const glm::dquat rx = ref::fromAxisAngle(glm::dvec3(1, 0, 0), kPi / 2);
  const glm::dvec3 y = ref::rotate(rz, glm::dvec3(1, 0, 0));
  EXPECT_NEAR(y.x, 0.0, 1e-15);
  EXPECT_NEAR(y.y, 1.0, 1e-15);
  EXPECT_NEAR(y.z, 0.0, 1e-15);
  // rz after rx: y -> z (rx) -> z (rz).
  const glm::dvec3 p = ref::rotate(ref::multiply(rz, rx), glm::dvec3(0, 1, 0));
  EXPECT_NEAR(p.z, 1.0, 1e-15);
  const glm::dvec3 p2 = ref::rotate(rz, ref::rotate(rx, glm::dvec3(0, 1, 0)));
  EXPECT_NEAR(glm::length(p - p2), 0.0, 1e-15);
}

// ---------------------------------------------------------------------------------------------
// Multiply, conjugate, inverse, norm, normalize

TEST(Multiply, MatchesLongDoubleAndGlm) {
  Rng rng(101);
  ErrorStats exact, vsGlm;
  constexpr std::size_t kCases = 2'000'000;
  for (std::size_t i = 0; i < kCases; ++i) {
    const glm::quat a = randomQuat(rng), b = randomQuat(rng);
    const glm::quat got = ref::multiply(a, b);
    const glm::dquat want = vkrot::test::composeExact(a, b);
    const glm::quat viaGlm = a * b;
    const double scale = kEpsF * length4(a) * length4(b);
    double e = 0, g = 0;
    for (int c = 0; c < 4; ++c) {
      e = std::max(e, std::abs(double(got[c]) - want[c]) / scale);
      g = std::max(g, std::abs(double(got[c]) - double(viaGlm[c])) / scale);
    }
    exact.add(e, i);
    vsGlm.add(g, i);
  }
  report("multiply<float> vs long double, per component", exact, "eps*|a||b|");
  report("multiply<float> vs glm operator*, per component", vsGlm, "eps*|a||b|");
  EXPECT_LE(exact.max, 3.0) << exact.worst;
  EXPECT_LE(vsGlm.max, 4.0) << vsGlm.worst;
}

TEST(Multiply, NotRenormalisedAndAssociative) {
  const glm::dquat a = ref::quatFromXyzw(0.0, 0.0, 0.0, 2.0);
  const glm::dquat b = ref::quatFromXyzw(0.0, 3.0, 0.0, 0.0);
  const glm::dquat ab = ref::multiply(a, b);
  EXPECT_EQ(ab.y, 6.0);
  // i j = k, j i = -k.
  const glm::dquat i = ref::quatFromXyzw(1.0, 0.0, 0.0, 0.0), j = ref::quatFromXyzw(0.0, 1.0, 0.0, 0.0);
  EXPECT_EQ(ref::multiply(i, j).z, 1.0);
  EXPECT_EQ(ref::multiply(j, i).z, -1.0);
  EXPECT_EQ(ref::multiply(i, i).w, -1.0);
}

TEST(Inverse, TimesOriginalIsIdentityForAllScales) {
  Rng rng(102);
  ErrorStats stats;
  for (std::size_t i = 0; i < 200'000; ++i) {
    const glm::quat q = randomQuat(rng, 1e-20, 1e20);
    const glm::quat inv = ref::inverse(q);
    const glm::dquat prod = vkrot::test::composeExact(q, inv);
    double e = std::abs(prod.w - 1.0);
    e = std::max({e, std::abs(prod.x), std::abs(prod.y), std::abs(prod.z)});
    stats.add(e / kEpsF, i);
  }
  report("inverse<float>: |q q^-1 - 1|, norms 1e-20..1e20", stats, "eps");
  EXPECT_LE(stats.max, 4.0) << stats.worst;
  EXPECT_TRUE(ref::conjugate(ref::quatFromXyzw(1.0f, 2.0f, 3.0f, 4.0f)) ==
              ref::quatFromXyzw(-1.0f, -2.0f, -3.0f, 4.0f));
  EXPECT_FALSE(allFinite(ref::inverse(ref::quatFromXyzw(0.0f, 0.0f, 0.0f, 0.0f))));
}

TEST(Norm, ScaleSafe) {
  for (float s : {1e-30f, 1e-20f, 1e-3f, 1.0f, 1e3f, 1e20f, 1e30f}) {
    const glm::quat q = ref::quatFromXyzw(0.5f * s, -0.5f * s, 0.5f * s, 0.5f * s);
    EXPECT_NEAR(ref::norm(q) / s, 1.0f, 2 * FLT_EPSILON) << s;
  }
  EXPECT_EQ(ref::norm(ref::quatFromXyzw(0.0f, 0.0f, 0.0f, 0.0f)), 0.0f);
  EXPECT_EQ(ref::norm(ref::quatFromXyzw(kInfF, 0.0f, 0.0f, 1.0f)), kInfF);
  EXPECT_TRUE(std::isnan(ref::norm(ref::quatFromXyzw(kNanF, 0.0f, 0.0f, 1.0f))));
  EXPECT_DOUBLE_EQ(ref::norm(ref::quatFromXyzw(0.0, 3e200, 0.0, 4e200)), 5e200);
}

TEST(Normalize, UnitForAllScalesAndNanForDegenerate) {
  Rng rng(103);
  ErrorStats stats;
  for (std::size_t i = 0; i < 1'000'000; ++i) {
    const glm::quat q = randomQuat(rng, 1e-30, 1e30);
    const glm::quat n = ref::normalize(q);
    stats.add(std::max(std::abs(length4(n) - 1.0) / kEpsF, angleBetween(n, toDouble(q)) / kEpsF), i);
  }
  report("normalize<float>: max(| |q|-1 |, angle), norms 1e-30..1e30", stats, "eps");
  EXPECT_LE(stats.max, 2.0) << stats.worst;
  for (const glm::quat& bad :
       {ref::quatFromXyzw(0.0f, 0.0f, 0.0f, 0.0f), ref::quatFromXyzw(kNanF, 0.0f, 0.0f, 1.0f),
        ref::quatFromXyzw(0.0f, kInfF, 0.0f, 1.0f), ref::quatFromXyzw(0.0f, 0.0f, 0.0f, -kInfF)}) {
    const glm::quat n = ref::normalize(bad);
    for (int c = 0; c < 4; ++c) EXPECT_TRUE(std::isnan(n[c]));
  }
}

// ---------------------------------------------------------------------------------------------
// Rotation of points

TEST(Rotate, FloatWithin8EpsOfDoubleForNonUnitQuaternions) {
  Rng rng(201);
  ErrorStats stats;
  constexpr std::size_t kCases = 2'000'000;
  for (std::size_t i = 0; i < kCases; ++i) {
    const glm::quat q = randomQuat(rng);  // norms 1e-3..1e3
    const glm::vec3 p = randomPoint(rng);
    stats.add(pointError(glm::dvec3(ref::rotate(q, p)), vkrot::test::rotateExact(q, p), lengthD(p), kEpsF), i);
  }
  report("rotate<float> vs double, |q| in 1e-3..1e3", stats, "eps*|p|");
  EXPECT_LE(stats.max, 8.0) << stats.worst;
}

TEST(Rotate, FloatWithin8EpsAtExtremeNorms) {
  Rng rng(202);
  ErrorStats stats;
  std::size_t index = 0;
  for (double norm : {1e-30, 1e-20, 1e-15, 1e15, 1e20, 1e30}) {
    for (int i = 0; i < 50'000; ++i, ++index) {
      const glm::quat q = randomQuat(rng, norm, norm * 1.01);
      const glm::vec3 p = randomPoint(rng);
      stats.add(pointError(glm::dvec3(ref::rotate(q, p)), vkrot::test::rotateExact(q, p), lengthD(p), kEpsF),
                index);
    }
  }
  report("rotate<float> vs double, |q| = 1e-30..1e30", stats, "eps*|p|");
  EXPECT_LE(stats.max, 8.0) << stats.worst;
}

TEST(RotateUnit, FloatWithin8EpsOfDouble) {
  Rng rng(203);
  ErrorStats rounded, normalised;
  constexpr std::size_t kCases = 2'000'000;
  for (std::size_t i = 0; i < kCases; ++i) {
    const glm::quat q = toFloat(randomUnit(rng));  // a unit quaternion rounded to float
    const glm::quat n = ref::normalize(randomQuat(rng));  // normalised in float
    const glm::vec3 p = randomPoint(rng);
    rounded.add(pointError(glm::dvec3(ref::rotateUnit(q, p)), vkrot::test::rotateExact(q, p), lengthD(p), kEpsF),
                i);
    normalised.add(
        pointError(glm::dvec3(ref::rotateUnit(n, p)), vkrot::test::rotateExact(n, p), lengthD(p), kEpsF), i);
  }
  report("rotateUnit<float> vs double, unit q rounded to float", rounded, "eps*|p|");
  report("rotateUnit<float> vs double, q normalised in float", normalised, "eps*|p|");
  EXPECT_LE(rounded.max, 8.0) << rounded.worst;
  EXPECT_LE(normalised.max, 8.0) << normalised.worst;
}

TEST(Rotate, DoubleWithin8EpsOfLongDouble) {
  Rng rng(204);
  ErrorStats stats, unit;
  for (std::size_t i = 0; i < 500'000; ++i) {
    const glm::quat q = randomQuat(rng);
    const glm::vec3 p = randomPoint(rng);
    const glm::dvec3 want = vkrot::test::rotateExact(q, p);
    stats.add(pointError(ref::rotate(toDouble(q), glm::dvec3(p)), want, lengthD(p), kEpsD), i);
    const glm::dquat n = ref::normalize(toDouble(q));
    unit.add(pointError(ref::rotateUnit(n, glm::dvec3(p)), want, lengthD(p), kEpsD), i);
  }
  report("rotate<double> vs long double", stats, "DBL_EPSILON*|p|");
  report("rotateUnit<double> (q normalised in double) vs long double", unit, "DBL_EPSILON*|p|");
  EXPECT_LE(stats.max, 8.0) << stats.worst;
  EXPECT_LE(unit.max, 8.0) << unit.worst;
}

TEST(Rotate, AgreesWithGlm) {
  Rng rng(205);
  ErrorStats vsOurs, glmVsExact;
  for (std::size_t i = 0; i < 1'000'000; ++i) {
    const glm::quat q = toFloat(randomUnit(rng));  // glm assumes a unit quaternion
    const glm::vec3 p = randomPoint(rng);
    const glm::dvec3 viaGlm(q * p);
    vsOurs.add(pointError(glm::dvec3(ref::rotate(q, p)), viaGlm, lengthD(p), kEpsF), i);
    glmVsExact.add(pointError(viaGlm, vkrot::test::rotateExact(q, p), lengthD(p), kEpsF), i);
  }
  report("rotate<float> vs glm::quat * vec3", vsOurs, "eps*|p|");
  report("glm::quat * vec3 vs double (for comparison)", glmVsExact, "eps*|p|");
  EXPECT_LE(vsOurs.max, 8.0) << vsOurs.worst;
}

TEST(Rotate, HalfTurnsAboutEachAxisAreExact) {
  const glm::vec3 p(1.0f, 2.0f, 3.0f);
  const glm::vec3 x = ref::rotate(ref::quatFromXyzw(1.0f, 0.0f, 0.0f, 0.0f), p);
  const glm::vec3 y = ref::rotate(ref::quatFromXyzw(0.0f, 1.0f, 0.0f, 0.0f), p);
  const glm::vec3 z = ref::rotate(ref::quatFromXyzw(0.0f, 0.0f, 1.0f, 0.0f), p);
  EXPECT_TRUE(x == glm::vec3(1.0f, -2.0f, -3.0f));
  EXPECT_TRUE(y == glm::vec3(-1.0f, 2.0f, -3.0f));
  EXPECT_TRUE(z == glm::vec3(-1.0f, -2.0f, 3.0f));
  // A non-unit half turn, and half turns via fromAxisAngle (cos(pi/2) is not 0 in float).
  const glm::vec3 z7 = ref::rotate(ref::quatFromXyzw(0.0f, 0.0f, -7.0f, 0.0f), p);
  EXPECT_LE(pointError(glm::dvec3(z7), glm::dvec3(z), lengthD(p), kEpsF), 8.0);
  for (int axis = 0; axis < 3; ++axis) {
    glm::vec3 a(0.0f);
    a[axis] = 1.0f;
    const glm::quat q = ref::fromAxisAngle(a, std::numbers::pi_v<float>);
    const glm::dvec3 want = vkrot::test::rotateExact(q, p);
    EXPECT_LE(pointError(glm::dvec3(ref::rotate(q, p)), want, lengthD(p), kEpsF), 8.0);
    glm::dvec3 ideal = -glm::dvec3(p);
    ideal[axis] = p[axis];
    EXPECT_LE(pointError(glm::dvec3(ref::rotate(q, p)), ideal, lengthD(p), kEpsF), 8.0);
  }
}

TEST(Rotate, IdentityAndTinyAngles) {
  const glm::vec3 p(0.3f, -4.0f, 1e3f);
  EXPECT_TRUE(ref::rotate(ref::quatFromXyzw(0.0f, 0.0f, 0.0f, 1.0f), p) == p);
  EXPECT_TRUE(ref::rotate(ref::quatFromXyzw(0.0f, 0.0f, 0.0f, -1e-20f), p) == p);
  EXPECT_TRUE(ref::rotateUnit(ref::quatFromXyzw(0.0f, 0.0f, 0.0f, 1.0f), p) == p);
  // 1e-7 rad about z: the point moves by 1e-7 |p_xy| in the y direction.
  const glm::quat q = ref::fromAxisAngle(glm::vec3(0.0f, 0.0f, 2.0f), 1e-7f);
  const glm::vec3 r = ref::rotate(q, glm::vec3(1.0f, 0.0f, 0.0f));
  EXPECT_FLOAT_EQ(r.y, 1e-7f);
  EXPECT_EQ(r.x, 1.0f);
  const glm::dvec3 want = vkrot::test::rotateExact(q, p);
  EXPECT_LE(pointError(glm::dvec3(ref::rotate(q, p)), want, lengthD(p), kEpsF), 8.0);
}

TEST(Rotate, ZeroAndNonFiniteQuaternionsGiveNonFinitePoints) {
  const glm::vec3 p(1.0f, 2.0f, 3.0f);
  const glm::vec3 zero = ref::rotate(ref::quatFromXyzw(0.0f, 0.0f, 0.0f, 0.0f), p);
  for (int c = 0; c < 3; ++c) EXPECT_TRUE(std::isnan(zero[c]));
  for (int c = 0; c < 4; ++c) {
    for (float bad : {kNanF, kInfF, -kInfF}) {
      glm::quat q = ref::quatFromXyzw(0.1f, 0.2f, 0.3f, 0.9f);
      q[c] = bad;
      EXPECT_FALSE(allFinite(ref::rotate(q, p))) << c << " " << bad;
      EXPECT_FALSE(allFinite(ref::rotate(glm::dquat(q), glm::dvec3(p)))) << c << " " << bad;
    }
  }
  for (int c = 0; c < 3; ++c) {
    for (float bad : {kNanF, kInfF}) {
      glm::vec3 bp = p;
      bp[c] = bad;
      EXPECT_FALSE(allFinite(ref::rotate(ref::quatFromXyzw(0.0f, 0.0f, 0.0f, 1.0f), bp)));
      EXPECT_FALSE(allFinite(ref::rotateUnit(ref::quatFromXyzw(0.1f, 0.2f, 0.3f, 0.9f), bp)));
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Rodrigues

TEST(Rodrigues, AxisAngleFloatWithin8EpsOfLongDouble) {
  Rng rng(301);
  ErrorStats stats;
  for (std::size_t i = 0; i < 2'000'000; ++i) {
    const glm::vec3 axis(randomDirection(rng) * logUniform(rng, 1e-3, 1e3));
    const float angle = static_cast<float>(uniform(rng, -2 * kPi, 2 * kPi));
    const glm::vec3 p = randomPoint(rng);
    const glm::dvec3 want = vkrot::test::rodriguesExact(glm::dvec3(axis), angle, p);
    stats.add(pointError(glm::dvec3(ref::rodriguesRotate(axis, angle, p)), want, lengthD(p), kEpsF), i);
  }
  report("rodriguesRotate<float>(axis, angle) vs long double", stats, "eps*|p|");
  EXPECT_LE(stats.max, 8.0) << stats.worst;
}

TEST(Rodrigues, PrecomputedTrigFloatWithin8EpsOfLongDouble) {
  // As the rotate_axis_angle kernel is fed: k, cos, sin and 2 sin^2(angle/2) computed in double
  // on the host and rounded to float.
  Rng rng(302);
  ErrorStats stats;
  for (std::size_t i = 0; i < 2'000'000; ++i) {
    const glm::dvec3 axis = randomDirection(rng) * logUniform(rng, 1e-3, 1e3);
    const double angle = uniform(rng, -2 * kPi, 2 * kPi);
    const glm::vec3 k(glm::normalize(axis));
    const double h = std::sin(0.5 * angle);
    const glm::vec3 p = randomPoint(rng);
    const glm::vec3 got = ref::rodriguesRotate(k, static_cast<float>(std::cos(angle)),
                                               static_cast<float>(std::sin(angle)),
                                               static_cast<float>(2 * h * h), p);
    stats.add(pointError(glm::dvec3(got), vkrot::test::rodriguesExact(axis, angle, p), lengthD(p), kEpsF), i);
  }
  report("rodriguesRotate<float>(k, c, s, omc) vs long double", stats, "eps*|p|");
  EXPECT_LE(stats.max, 8.0) << stats.worst;
}

TEST(Rodrigues, DoubleAgreesWithQuaternionRotation) {
  Rng rng(303);
  ErrorStats stats;
  for (std::size_t i = 0; i < 500'000; ++i) {
    const glm::dvec3 axis = randomDirection(rng) * logUniform(rng, 1e-20, 1e20);
    const double angle = uniform(rng, -2 * kPi, 2 * kPi);
    const glm::vec3 p = randomPoint(rng);
    const glm::dvec3 viaQuat = ref::rotate(ref::fromAxisAngle(axis, angle), glm::dvec3(p));
    stats.add(pointError(ref::rodriguesRotate(axis, angle, glm::dvec3(p)), viaQuat, lengthD(p), kEpsD), i);
  }
  report("rodriguesRotate<double> vs rotate(fromAxisAngle)", stats, "DBL_EPSILON*|p|");
  EXPECT_LE(stats.max, 16.0) << stats.worst;
}

TEST(Rodrigues, ZeroAxisAndNonFinite) {
  const glm::vec3 p(1.0f, -2.0f, 3.0f);
  const glm::vec3 zero(0.0f);
  EXPECT_TRUE(ref::rodriguesRotate(zero, 0.0f, p) == p);
  EXPECT_TRUE(ref::rodriguesRotate(glm::vec3(-0.0f, 0.0f, -0.0f), -0.0f, p) == p);
  for (float angle : {1e-30f, 1.0f, -3.0f, kNanF}) {
    const glm::vec3 r = ref::rodriguesRotate(zero, angle, p);
    for (int c = 0; c < 3; ++c) EXPECT_TRUE(std::isnan(r[c])) << angle;
  }
  EXPECT_FALSE(allFinite(ref::rodriguesRotate(glm::vec3(1.0f, 0.0f, 0.0f), kNanF, p)));
  EXPECT_FALSE(allFinite(ref::rodriguesRotate(glm::vec3(1.0f, 0.0f, 0.0f), kInfF, p)));
  EXPECT_FALSE(allFinite(ref::rodriguesRotate(glm::vec3(kInfF, 0.0f, 0.0f), 1.0f, p)));
  EXPECT_FALSE(allFinite(ref::rodriguesRotate(glm::vec3(0.0f, kNanF, 0.0f), 1.0f, p)));
  EXPECT_FALSE(allFinite(ref::rodriguesRotate(glm::vec3(0.0f, 0.0f, 1.0f), 1.0f, glm::vec3(kNanF, 0, 0))));
  // Tiny and huge axes work like unit ones.
  for (float s : {1e-30f, 1e30f}) {
    const glm::vec3 r = ref::rodriguesRotate(glm::vec3(0.0f, 0.0f, s), std::numbers::pi_v<float> / 2, p);
    const glm::dvec3 want = vkrot::test::rodriguesExact(glm::dvec3(0, 0, 1), std::numbers::pi_v<float> / 2, p);
    EXPECT_LE(pointError(glm::dvec3(r), want, lengthD(p), kEpsF), 8.0) << s;
  }
}

// ---------------------------------------------------------------------------------------------
// Axis-angle

TEST(AxisAngle, FromAxisAngleMatchesDefinitionAndZeroAxis) {
  const glm::dquat q = ref::fromAxisAngle(glm::dvec3(0.0, 3.0, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(q.y, std::sin(0.5));
  EXPECT_DOUBLE_EQ(q.w, std::cos(0.5));
  EXPECT_TRUE(ref::fromAxisAngle(glm::vec3(0.0f), 0.0f) == ref::quatFromXyzw(0.0f, 0.0f, 0.0f, 1.0f));
  EXPECT_FALSE(allFinite(ref::fromAxisAngle(glm::vec3(0.0f), 0.5f)));
  EXPECT_FALSE(allFinite(ref::fromAxisAngle(glm::vec3(kNanF, 0.0f, 0.0f), 0.5f)));
  const glm::quat tiny = ref::fromAxisAngle(glm::vec3(1e-30f, 0.0f, 0.0f), 1.0f);
  EXPECT_FLOAT_EQ(tiny.x, std::sin(0.5f));
}

TEST(AxisAngle, RoundTripIncludingNearZeroAndHalfTurn) {
  Rng rng(401);
  ErrorStats stats;
  for (std::size_t i = 0; i < 500'000; ++i) {
    const glm::dvec3 n = randomDirection(rng);
    const double angle = i % 3 == 0 ? logUniform(rng, 1e-12, kPi)
                                    : (i % 3 == 1 ? kPi - logUniform(rng, 1e-12, 1.0) : uniform(rng, 0, kPi));
    const glm::dquat q = scaledBy(ref::fromAxisAngle(n, angle), (i % 2 ? -1 : 1) * logUniform(rng, 1e-3, 1e3));
    const ref::AxisAngle<double> aa = ref::toAxisAngle(q);
    ASSERT_GE(aa.angle, 0.0);
    ASSERT_LE(aa.angle, kPi);
    ASSERT_NEAR(glm::length(aa.axis), 1.0, 4 * kEpsD);
    stats.add(vkrot::test::rotationAngleBetween(ref::fromAxisAngle(aa.axis, aa.angle), q), i);
  }
  report("fromAxisAngle(toAxisAngle(q)) <double>", stats, "rad");
  EXPECT_LE(stats.max, 8 * kEpsD);
  const ref::AxisAngle<float> id = ref::toAxisAngle(ref::quatFromXyzw(0.0f, 0.0f, 0.0f, -3.0f));
  EXPECT_EQ(id.angle, 0.0f);
  EXPECT_TRUE(id.axis == glm::vec3(1.0f, 0.0f, 0.0f));
  const ref::AxisAngle<float> tiny = ref::toAxisAngle(ref::quatFromXyzw(0.0f, -1e-25f, 0.0f, -1.0f));
  EXPECT_FLOAT_EQ(tiny.angle, 2e-25f);
  EXPECT_TRUE(tiny.axis == glm::vec3(0.0f, 1.0f, 0.0f));
  const ref::AxisAngle<float> half = ref::toAxisAngle(ref::quatFromXyzw(0.0f, 0.0f, 5.0f, 0.0f));
  EXPECT_FLOAT_EQ(half.angle, std::numbers::pi_v<float>);
  EXPECT_TRUE(std::isnan(ref::toAxisAngle(ref::quatFromXyzw(0.0f, 0.0f, 0.0f, 0.0f)).angle));
}

// ---------------------------------------------------------------------------------------------
// Slerp

struct SlerpCase {
  glm::quat q0, q1;
  float t;
};

// q0 random of any norm; q1 at a quaternion-space angle theta from it (a rotation of 2 theta),
// drawn per `kind`: 0 unrelated, 1 theta log-uniform in [5e-8, pi], 2 near-antipodal
// theta = pi - delta with delta log-uniform in [1e-7, 0.1], 3 a few float ulps apart.
SlerpCase randomSlerpCase(Rng& rng, int kind) {
  SlerpCase c;
  const glm::dquat a = randomUnit(rng);
  glm::dquat b;
  switch (kind) {
    case 0: b = randomUnit(rng); break;
    case 1: b = ref::multiply(a, halfAngleQuat(randomDirection(rng), logUniform(rng, 5e-8, kPi))); break;
    case 2: b = ref::multiply(a, halfAngleQuat(randomDirection(rng), kPi - logUniform(rng, 1e-7, 0.1))); break;
    default: {
      b = a;
      for (int k = 0; k < 4; ++k) b[k] += uniform(rng, -3, 3) * kEpsF * std::abs(a[k]);
    }
  }
  c.q0 = toFloat(scaledBy(a, logUniform(rng, 1e-3, 1e3)));
  c.q1 = toFloat(scaledBy(b, logUniform(rng, 1e-3, 1e3)));
  c.t = static_cast<float>(uniform(rng, -0.5, 1.5));
  return c;
}

// Quaternion-space angle between the (normalised) inputs, in long double.
double inputAngle(const glm::quat& q0, const glm::quat& q1) {
  const glm::dquat a = toDouble(q0), b = toDouble(q1);
  const double aligned = vkrot::test::rotationAngleBetween(a, b);  // in [0, pi/2]
  return glm::dot(a, b) < 0 ? kPi - aligned : aligned;
}

// Angle error of a float slerp against slerpExact. For the shortest path with the inputs within
// 1e-6 of perpendicular, the float and long double flip decisions may differ and both paths
// are shortest: the smaller error counts.
double slerpAngleError(const glm::quat& got, const SlerpCase& c, bool shortest) {
  const double e = angleBetween(got, vkrot::test::slerpExact(c.q0, c.q1, c.t, shortest));
  const glm::dquat a = ref::normalize(toDouble(c.q0)), b = ref::normalize(toDouble(c.q1));
  if (!shortest || std::abs(glm::dot(a, b)) > 1e-6) return e;
  const glm::quat minusQ1 = ref::quatFromXyzw(-c.q1.x, -c.q1.y, -c.q1.z, -c.q1.w);
  return std::min(angleBetween(got, vkrot::test::slerpExact(c.q0, c.q1, c.t, false)),
                  angleBetween(got, vkrot::test::slerpExact(c.q0, minusQ1, c.t, false)));
}

void runSlerpAccuracy(ref::SlerpPath path, std::uint64_t seed, double maxInputAngle, const char* name) {
  Rng rng(seed);
  const bool shortest = path == ref::SlerpPath::Shortest;
  ErrorStats angle, norm;
  constexpr std::size_t kCases = 1'000'000;
  std::size_t i = 0;
  for (std::size_t attempt = 0; i < kCases; ++attempt) {
    const SlerpCase c = randomSlerpCase(rng, static_cast<int>(attempt % 4));
    if (inputAngle(c.q0, c.q1) > maxInputAngle) continue;
    const glm::quat got = ref::slerp(c.q0, c.q1, c.t, path);
    angle.add(slerpAngleError(got, c, shortest), i);
    norm.add(std::abs(length4(got) - 1.0) / kEpsF, i);
    ++i;
  }
  report(std::string("slerp<float> ") + name + " vs long double, angle error", angle, "rad");
  report(std::string("slerp<float> ") + name + ", | |q|-1 |", norm, "eps");
  EXPECT_LE(angle.max, 4e-7) << angle.worst;
  EXPECT_LE(norm.max, 4.0) << norm.worst;
}

TEST(Slerp, ShortestFloatWithinBoundAllAngles) {
  // Random pairs, angles log-uniform from 1e-7 rad to antipodal, near-antipodal and ulp-close
  // pairs, t in [-0.5, 1.5].
  runSlerpAccuracy(ref::SlerpPath::Shortest, 501, kPi, "Shortest");
}

// Condition number of slerp at input angle W: how far an input rounding (~eps) moves the result.
// Out of the plane of a and b that is |w0| + |w1| = (|sin((1-t) W)| + |sin(t W)|) / sin W, which
// grows like 1/|a + b| as W -> pi (the great circle through a and b ~ -a turns with the
// direction of a + b); along the arc it is |1 - t| + |t| (2 at t = -0.5 or 1.5).
double slerpCondition(double omega, double t) {
  const double along = std::abs(1 - t) + std::abs(t);
  if (omega < 1e-4) return along;
  return std::max(along, (std::abs(std::sin((1 - t) * omega)) + std::abs(std::sin(t * omega))) / std::sin(omega));
}

TEST(Slerp, DirectFloatWithinBoundUpToRightAngle) {
  // Direct differs from Shortest only for input angles above pi/2, where it takes the long
  // way and its condition number (slerpCondition) grows without bound towards antipodal inputs
  // (~4 at pi - 0.5, ~200 at pi - 1e-2): the float rounding of the normalised inputs alone then
  // exceeds 4e-7 rad, whatever the formula. The bound is tested up to pi/2 here, and the long
  // way up to pi - 1e-2 against its conditioning below.
  runSlerpAccuracy(ref::SlerpPath::Direct, 502, kPi / 2, "Direct (input angle <= pi/2)");
}

TEST(Slerp, DirectLongWayErrorFollowsConditioning) {
  Rng rng(503);
  ErrorStats scaled;
  std::size_t i = 0;
  for (std::size_t attempt = 0; i < 300'000; ++attempt) {
    SlerpCase c = randomSlerpCase(rng, 1 + static_cast<int>(attempt % 2));
    const double theta = inputAngle(c.q0, c.q1);
    if (theta <= kPi / 2 || theta > kPi - 1e-2) continue;
    const glm::quat got = ref::slerp(c.q0, c.q1, c.t, ref::SlerpPath::Direct);
    scaled.add(slerpAngleError(got, c, false) / (kEpsF * slerpCondition(theta, c.t)), i++);
  }
  report("slerp<float> Direct, input angle in (pi/2, pi-1e-2], error / condition", scaled, "eps");
  EXPECT_LE(scaled.max, 5.0) << scaled.worst;
}

TEST(Slerp, DoubleWithinBound) {
  Rng rng(504);
  ErrorStats shortest, direct;
  for (std::size_t i = 0; i < 300'000; ++i) {
    const SlerpCase c = randomSlerpCase(rng, static_cast<int>(i % 4));
    const glm::dquat got = ref::slerp(toDouble(c.q0), toDouble(c.q1), double(c.t));
    shortest.add(vkrot::test::rotationAngleBetween(got, vkrot::test::slerpExact(c.q0, c.q1, c.t, true)), i);
    if (inputAngle(c.q0, c.q1) <= kPi / 2) {
      const glm::dquat d = ref::slerp(toDouble(c.q0), toDouble(c.q1), double(c.t), ref::SlerpPath::Direct);
      direct.add(vkrot::test::rotationAngleBetween(d, vkrot::test::slerpExact(c.q0, c.q1, c.t, false)), i);
    }
  }
  report("slerp<double> Shortest vs long double, angle error", shortest, "rad");
  report("slerp<double> Direct (input angle <= pi/2) vs long double, angle error", direct, "rad");
  EXPECT_LE(shortest.max, 2e-15);
  EXPECT_LE(direct.max, 2e-15);
}

TEST(Slerp, DoubleMatchesGlmSlerp) {
  // glm::slerp takes acos(dot), accurate away from dot = 1; compared at input angles >= 1e-3.
  Rng rng(505);
  ErrorStats stats;
  for (std::size_t i = 0; i < 300'000; ++i) {
    const glm::dquat a = randomUnit(rng);
    const glm::dquat b = ref::multiply(a, halfAngleQuat(randomDirection(rng), uniform(rng, 1e-3, kPi - 1e-3)));
    const double t = uniform(rng, 0, 1);
    stats.add(vkrot::test::rotationAngleBetween(ref::slerp(a, b, t), glm::slerp(a, b, t)), i);
  }
  report("slerp<double> vs glm::slerp<double>", stats, "rad");
  EXPECT_LE(stats.max, 1e-12);
}

TEST(Slerp, EndpointsAndExtrapolation) {
  Rng rng(506);
  ErrorStats ends;
  for (std::size_t i = 0; i < 200'000; ++i) {
    const SlerpCase c = randomSlerpCase(rng, static_cast<int>(i % 4));
    for (ref::SlerpPath path : {ref::SlerpPath::Shortest, ref::SlerpPath::Direct}) {
      const glm::quat s0 = ref::slerp(c.q0, c.q1, 0.0f, path);
      const glm::quat s1 = ref::slerp(c.q0, c.q1, 1.0f, path);
      // As rotations (sign-insensitive): q0 at t = 0, q1 at t = 1 whichever the path.
      ends.add(angleBetween(s0, toDouble(c.q0)), i);
      ends.add(angleBetween(s1, toDouble(c.q1)), i);
      // And as quaternions: q0 itself, and q1 or -q1 as the path says.
      ASSERT_GT(glm::dot(toDouble(s0), toDouble(c.q0)), 0.0);
      const bool flip = path == ref::SlerpPath::Shortest && glm::dot(toDouble(c.q0), toDouble(c.q1)) < 0;
      if (std::abs(glm::dot(ref::normalize(toDouble(c.q0)), ref::normalize(toDouble(c.q1)))) > 1e-6) {
        ASSERT_EQ(glm::dot(toDouble(s1), toDouble(c.q1)) < 0, flip) << i;
      }
    }
  }
  report("slerp<float> at t = 0 and t = 1 vs the inputs", ends, "rad");
  EXPECT_LE(ends.max, 4e-7);
  // Extrapolation along the great circle: t = -0.5 and 1.5 about a fixed axis.
  const glm::quat a = ref::fromAxisAngle(glm::vec3(0.0f, 0.0f, 1.0f), 0.2f);
  const glm::quat b = ref::fromAxisAngle(glm::vec3(0.0f, 0.0f, 1.0f), 1.0f);
  for (float t : {-0.5f, 0.0f, 0.25f, 1.0f, 1.5f}) {
    const glm::quat s = ref::slerp(a, b, t);
    const glm::dquat want = ref::fromAxisAngle(glm::dvec3(0, 0, 1), 0.2 + 0.8 * double(t));
    EXPECT_LE(angleBetween(s, want), 4e-7) << t;
  }
}

TEST(Slerp, IdenticalAntipodalAndNearAntipodalInputs) {
  const glm::quat q = ref::normalize(ref::quatFromXyzw(0.1f, -0.7f, 0.3f, 0.5f));
  const glm::quat minusQ = ref::quatFromXyzw(-q.x, -q.y, -q.z, -q.w);
  for (float t : {-0.5f, 0.0f, 0.3f, 1.0f, 1.5f}) {
    const glm::quat same = ref::slerp(q, q, t);
    EXPECT_LE(angleBetween(same, toDouble(q)), 4e-7) << t;
    EXPECT_GT(glm::dot(same, q), 0.99f);
    // Antipodal inputs are the same rotation: Shortest stays on q.
    const glm::quat anti = ref::slerp(q, minusQ, t);
    EXPECT_LE(angleBetween(anti, toDouble(q)), 4e-7) << t;
    EXPECT_GT(glm::dot(anti, q), 0.99f) << t;
    // Scaled copies are the same too.
    EXPECT_LE(angleBetween(ref::slerp(q * 1e-20f, minusQ * 1e20f, t), toDouble(q)), 4e-7) << t;
  }
  // Near-antipodal: 1e-3 .. 1e-7 rad away from -q, both paths.
  Rng rng(507);
  for (double delta : {1e-3, 1e-5, 1e-7}) {
    for (int k = 0; k < 100; ++k) {
      const glm::dquat a = randomUnit(rng);
      const glm::dquat b = ref::multiply(a, halfAngleQuat(randomDirection(rng), kPi - delta));
      const glm::quat q0 = toFloat(a), q1 = toFloat(b);
      for (float t : {-0.5f, 0.0f, 0.5f, 1.0f, 1.5f}) {
        const glm::quat s = ref::slerp(q0, q1, t);
        EXPECT_LE(angleBetween(s, vkrot::test::slerpExact(q0, q1, t, true)), 4e-7) << delta << " " << t;
        EXPECT_NEAR(length4(s), 1.0, 4 * kEpsF);
        const glm::quat d = ref::slerp(q0, q1, t, ref::SlerpPath::Direct);
        EXPECT_TRUE(allFinite(d));
        EXPECT_NEAR(length4(d), 1.0, 4 * kEpsF);
      }
    }
  }
}

TEST(Slerp, TinyAnglesHaveNoLerpCliff) {
  // Angle linear in t down to 1e-7 rad: the rotation from q0 to slerp(t) is t times the whole.
  Rng rng(508);
  for (double theta : {5e-8, 1e-7, 1e-6, 1e-5, 1e-4, 1e-3}) {
    const glm::dvec3 n = randomDirection(rng);
    const glm::dquat q1 = halfAngleQuat(n, theta);
    const glm::dquat identity = ref::quatFromXyzw(0.0, 0.0, 0.0, 1.0);
    for (double t : {0.25, 0.5, 0.75}) {
      const glm::dquat s = ref::slerp(identity, q1, t);
      EXPECT_NEAR(vkrot::test::rotationAngleBetween(s, identity), theta * t, 1e-15 + 1e-12 * theta);
      const glm::quat sf = ref::slerp(toFloat(identity), toFloat(q1), float(t));
      EXPECT_LE(angleBetween(sf, vkrot::test::slerpExact(toFloat(identity), toFloat(q1), t, true)), 4e-7);
    }
  }
}

TEST(Slerp, ArcFormIsBitIdentical) {
  Rng rng(509);
  for (std::size_t i = 0; i < 200'000; ++i) {
    const SlerpCase c = randomSlerpCase(rng, static_cast<int>(i % 4));
    const ref::SlerpPath path = i % 8 < 4 ? ref::SlerpPath::Shortest : ref::SlerpPath::Direct;
    const glm::quat direct = ref::slerp(c.q0, c.q1, c.t, path);
    const glm::quat viaArc = ref::slerpOnArc(ref::slerpArc(c.q0, c.q1, path), c.t);
    ASSERT_EQ(std::memcmp(&direct, &viaArc, sizeof direct), 0) << i;
    const glm::dquat dd = ref::slerp(toDouble(c.q0), toDouble(c.q1), double(c.t), path);
    const glm::dquat da = ref::slerpOnArc(ref::slerpArc(toDouble(c.q0), toDouble(c.q1), path), double(c.t));
    ASSERT_EQ(std::memcmp(&dd, &da, sizeof dd), 0) << i;
  }
  const ref::SlerpArc<float> arc =
      ref::slerpArc(ref::quatFromXyzw(0.0f, 0.0f, 0.0f, 2.0f), ref::quatFromXyzw(0.0f, 0.0f, 0.0f, -3.0f));
  EXPECT_TRUE(arc.b == ref::quatFromXyzw(0.0f, 0.0f, 0.0f, 1.0f));
  EXPECT_EQ(arc.omega, 0.0f);
  EXPECT_EQ(arc.sincOmega, 1.0f);
}

TEST(Slerp, ZeroAndNonFiniteInputsGiveNan) {
  const glm::quat q = ref::quatFromXyzw(0.0f, 0.0f, 0.0f, 1.0f);
  const glm::quat zero = ref::quatFromXyzw(0.0f, 0.0f, 0.0f, 0.0f);
  EXPECT_FALSE(allFinite(ref::slerp(zero, q, 0.5f)));
  EXPECT_FALSE(allFinite(ref::slerp(q, zero, 0.0f)));
  EXPECT_FALSE(allFinite(ref::slerp(q, ref::quatFromXyzw(kNanF, 0.0f, 0.0f, 1.0f), 0.5f)));
  EXPECT_FALSE(allFinite(ref::slerp(q, ref::quatFromXyzw(0.0f, kInfF, 0.0f, 1.0f), 0.5f)));
  EXPECT_FALSE(allFinite(ref::slerp(q, q, kNanF)));
  EXPECT_FALSE(allFinite(ref::slerp(toDouble(zero), toDouble(q), 0.5)));
}

TEST(Nlerp, EndpointsPathAndMidpoint) {
  Rng rng(510);
  for (std::size_t i = 0; i < 100'000; ++i) {
    const glm::quat a = ref::normalize(randomQuat(rng)), b = ref::normalize(randomQuat(rng));
    const glm::quat n0 = ref::nlerp(a, b, 0.0f), n1 = ref::nlerp(a, b, 1.0f);
    ASSERT_LE(angleBetween(n0, toDouble(a)), 4e-7);
    ASSERT_LE(angleBetween(n1, toDouble(b)), 4e-7);
    ASSERT_GT(glm::dot(ref::nlerp(a, b, 1.0f, ref::SlerpPath::Direct), b), 0.0f);
    ASSERT_NEAR(length4(ref::nlerp(a, b, 0.3f)), 1.0, 4 * kEpsF);
    if (std::abs(glm::dot(toDouble(a), toDouble(b))) < 1e-6) continue;  // flip is a coin toss
    ASSERT_EQ(glm::dot(n1, b) < 0, glm::dot(a, b) < 0);
    // At t = 1/2 nlerp and slerp meet (the chord midpoint lies on the arc's bisector).
    ASSERT_LE(angleBetween(ref::nlerp(a, b, 0.5f), vkrot::test::slerpExact(a, b, 0.5, true)), 4e-7);
  }
  EXPECT_FALSE(allFinite(ref::nlerp(ref::quatFromXyzw(0.0f, 0.0f, 0.0f, 1.0f),
                                    ref::quatFromXyzw(0.0f, 0.0f, 0.0f, -1.0f), 0.5f,
                                    ref::SlerpPath::Direct)));
}

// ---------------------------------------------------------------------------------------------
// Shader helpers

TEST(Atan2NonNegative, FloatPolynomialWithinFewUlp) {
  Rng rng(601);
  ErrorStats stats;
  for (std::size_t i = 0; i < 2'000'000; ++i) {
    // Half over all scales, half in the unit square (where y/x just above tan(pi/8) is worst).
    const bool wide = i % 2 == 0;
    const float y = static_cast<float>(wide ? logUniform(rng, 1e-30, 1e30) : uniform(rng, 0, 1));
    const float x = static_cast<float>(wide ? y * logUniform(rng, 1e-3, 1e3) : uniform(rng, 0, 1));
    const double want = std::atan2(double(y), double(x));
    const float got = ref::atan2NonNegative(y, x);
    // ULP of the float result (the spacing just above |want|).
    const double ulp = std::nextafter(static_cast<float>(want), kInfF) - static_cast<float>(want);
    stats.add(std::abs(got - want) / ulp, i);
  }
  report("atan2NonNegative<float> vs std::atan2(double)", stats, "ulp");
  EXPECT_LE(stats.max, 3.5) << stats.worst;  // quat.glsl says ~2 ULP; 3.2 is reached near y/x = 0.44
  EXPECT_EQ(ref::atan2NonNegative(0.0f, 0.0f), 0.0f);
  EXPECT_EQ(ref::atan2NonNegative(0.0f, 1.0f), 0.0f);
  EXPECT_FLOAT_EQ(ref::atan2NonNegative(1.0f, 0.0f), std::numbers::pi_v<float> / 2);
  EXPECT_FLOAT_EQ(ref::atan2NonNegative(1.0f, 1.0f), std::numbers::pi_v<float> / 4);
  EXPECT_TRUE(std::isnan(ref::atan2NonNegative(kNanF, 1.0f)));
  EXPECT_TRUE(std::isnan(ref::atan2NonNegative(1.0f, kNanF)));
  EXPECT_EQ(ref::atan2NonNegative(3.0, 4.0), std::atan2(3.0, 4.0));
}

TEST(Sinc, AccurateAcrossTheSeriesSwitch) {
  Rng rng(602);
  ErrorStats f, d;
  for (std::size_t i = 0; i < 1'000'000; ++i) {
    const double x = (i % 2 ? 1 : -1) * (i % 3 ? logUniform(rng, 1e-10, 3.0) : uniform(rng, 0.2, 0.3));
    const long double xl = x;
    const double want = static_cast<double>(std::sin(xl) / xl);
    const float xf = static_cast<float>(x);
    const double wantF = static_cast<double>(std::sin(static_cast<long double>(xf)) / xf);
    f.add(std::abs(ref::sinc(xf) - wantF) / (kEpsF * wantF), i);
    d.add(std::abs(ref::sinc(x) - want) / (kEpsD * want), i);
  }
  report("sinc<float> on [-3, 3], relative", f, "eps");
  report("sinc<double> on [-3, 3], relative", d, "DBL_EPSILON");
  EXPECT_LE(f.max, 2.0) << f.worst;
  EXPECT_LE(d.max, 2.0) << d.worst;
  EXPECT_EQ(ref::sinc(0.0f), 1.0f);
  EXPECT_EQ(ref::sinc(0.0), 1.0);
  EXPECT_FLOAT_EQ(ref::sinc(std::numbers::pi_v<float> / 2), 2 / std::numbers::pi_v<float>);
}

// ---------------------------------------------------------------------------------------------
// Matrices

TEST(Matrix, ToMatrixMatchesRotateAndGlm) {
  Rng rng(701);
  ErrorStats vsRotate, vsGlm;
  for (std::size_t i = 0; i < 500'000; ++i) {
    const glm::quat q = randomQuat(rng);
    const glm::vec3 p = randomPoint(rng);
    const glm::mat3 m = ref::toMatrix(q);
    vsRotate.add(pointError(glm::dvec3(m * p), vkrot::test::rotateExact(q, p), lengthD(p), kEpsF), i);
    const glm::mat3 g = glm::mat3_cast(ref::normalize(q));
    double e = 0;
    for (int c = 0; c < 3; ++c)
      for (int r = 0; r < 3; ++r) e = std::max(e, std::abs(double(m[c][r]) - double(g[c][r])));
    vsGlm.add(e / kEpsF, i);
  }
  report("toMatrix<float>(q) * p vs double", vsRotate, "eps*|p|");
  report("toMatrix<float> vs glm::mat3_cast(normalize(q)), per element", vsGlm, "eps");
  EXPECT_LE(vsRotate.max, 8.0) << vsRotate.worst;
  EXPECT_LE(vsGlm.max, 8.0) << vsGlm.worst;
  EXPECT_FALSE(allFinite(ref::toMatrix(ref::quatFromXyzw(0.0f, 0.0f, 0.0f, 0.0f))[0]));
}

TEST(Matrix, FromMatrixRoundTripAndGlmQuatCast) {
  Rng rng(702);
  ErrorStats roundTrip, vsGlm;
  for (std::size_t i = 0; i < 500'000; ++i) {
    glm::dquat q;
    switch (i % 3) {
      case 0: q = randomUnit(rng); break;
      case 1: q = halfAngleQuat(randomDirection(rng), kPi / 2 - logUniform(rng, 1e-12, 1e-1)); break;  // ~180 deg
      default: q = halfAngleQuat(randomDirection(rng), logUniform(rng, 1e-12, 1e-1)); break;  // ~0 deg
    }
    const glm::dmat3 m = ref::toMatrix(q);
    const glm::dquat back = ref::fromMatrix(m);
    ASSERT_GE(back.w, 0.0);
    ASSERT_NEAR(length4(back), 1.0, 4 * kEpsD);
    roundTrip.add(vkrot::test::rotationAngleBetween(back, q) / kEpsD, i);
    vsGlm.add(vkrot::test::rotationAngleBetween(back, glm::quat_cast(m)) / kEpsD, i);
  }
  report("fromMatrix(toMatrix(q)) <double>", roundTrip, "DBL_EPSILON rad");
  report("fromMatrix<double> vs glm::quat_cast (up to sign)", vsGlm, "DBL_EPSILON rad");
  EXPECT_LE(roundTrip.max, 16.0) << roundTrip.worst;
  EXPECT_LE(vsGlm.max, 16.0) << vsGlm.worst;
  // Half turns about each axis (trace -1) and the identity.
  for (int axis = 0; axis < 3; ++axis) {
    glm::dquat h = ref::quatFromXyzw(0.0, 0.0, 0.0, 0.0);
    h[axis] = 1.0;
    const glm::dquat back = ref::fromMatrix(ref::toMatrix(h));
    EXPECT_TRUE(back == h) << axis;
  }
  EXPECT_TRUE(ref::fromMatrix(glm::dmat3(1.0)) == ref::quatFromXyzw(0.0, 0.0, 0.0, 1.0));
  // A slightly non-orthonormal matrix still gives a unit quaternion near the rotation.
  glm::dmat3 m = ref::toMatrix(ref::quatFromXyzw(0.1, 0.2, 0.3, 0.9));
  m[0][1] += 1e-6;
  const glm::dquat near = ref::fromMatrix(m);
  EXPECT_NEAR(length4(near), 1.0, 4 * kEpsD);
  EXPECT_LE(vkrot::test::rotationAngleBetween(near, ref::quatFromXyzw(0.1, 0.2, 0.3, 0.9)), 2e-6);
}

// ---------------------------------------------------------------------------------------------
// Euler angles

TEST(Euler, ParseAndToString) {
  ref::EulerSequence seq;
  EXPECT_EQ(allSequences().size(), 24u);
  ASSERT_TRUE(ref::parseEulerSequence("zyx", true, seq));
  EXPECT_EQ(seq.axes, (std::array<int, 3>{2, 1, 0}));
  EXPECT_EQ(ref::toString(seq), "zyx (intrinsic)");
  ASSERT_TRUE(ref::parseEulerSequence("xzx", false, seq));
  EXPECT_EQ(seq.axes, (std::array<int, 3>{0, 2, 0}));
  EXPECT_FALSE(seq.intrinsic);
  EXPECT_EQ(ref::toString(seq), "xzx (extrinsic)");
  for (const char* bad : {"", "x", "xy", "xxy", "xyy", "zzz", "xyzx", "abc", "XYZ", "x y", "xyw"}) {
    ref::EulerSequence untouched;
    EXPECT_FALSE(ref::parseEulerSequence(bad, true, untouched)) << bad;
    EXPECT_EQ(untouched.axes, (std::array<int, 3>{2, 1, 0})) << bad;
  }
}

TEST(Euler, DocumentedMeaningAndGlm) {
  ref::EulerSequence zyx, xyzExtrinsic;
  ASSERT_TRUE(ref::parseEulerSequence("zyx", true, zyx));
  ASSERT_TRUE(ref::parseEulerSequence("xyz", false, xyzExtrinsic));
  Rng rng(801);
  for (int i = 0; i < 10'000; ++i) {
    const double yaw = uniform(rng, -kPi, kPi), pitch = uniform(rng, -1.5, 1.5), roll = uniform(rng, -kPi, kPi);
    const glm::dquat q = ref::fromEuler(zyx, glm::dvec3(yaw, pitch, roll));
    // R = Rz(yaw) Ry(pitch) Rx(roll), = extrinsic xyz with (roll, pitch, yaw).
    const glm::dquat composed = ref::multiply(
        ref::multiply(ref::fromAxisAngle(glm::dvec3(0, 0, 1), yaw), ref::fromAxisAngle(glm::dvec3(0, 1, 0), pitch)),
        ref::fromAxisAngle(glm::dvec3(1, 0, 0), roll));
    ASSERT_LE(vkrot::test::rotationAngleBetween(q, composed), 1e-15);
    ASSERT_LE(vkrot::test::rotationAngleBetween(q, ref::fromEuler(xyzExtrinsic, glm::dvec3(roll, pitch, yaw))), 1e-15);
    ASSERT_LE(vkrot::test::rotationAngleBetween(q, glm::quat_cast(glm::dmat3(glm::eulerAngleZYX(yaw, pitch, roll)))),
              1e-15);
    // glm's quat(vec3) is extrinsic xyz too, and eulerAngles() its inverse away from lock.
    ASSERT_LE(vkrot::test::rotationAngleBetween(q, glm::dquat(glm::dvec3(roll, pitch, yaw))), 1e-15);
    const glm::dvec3 e = ref::toEuler(xyzExtrinsic, q);
    const glm::dvec3 g = glm::eulerAngles(q);
    for (int c = 0; c < 3; ++c) ASSERT_NEAR(e[c], g[c], 1e-12) << i;
    const glm::dvec3 ypr = ref::toEuler(zyx, q);
    ASSERT_NEAR(ypr.x, yaw, 1e-12);
    ASSERT_NEAR(ypr.y, pitch, 1e-12);
    ASSERT_NEAR(ypr.z, roll, 1e-12);
  }
}

template <class T> void checkEulerRange(const ref::EulerSequence& seq, const glm::vec<3, T>& e) {
  const T pi = std::numbers::pi_v<T>;
  if (isProper(seq)) {
    ASSERT_GE(e[1], T(0)) << ref::toString(seq);
    ASSERT_LE(e[1], pi) << ref::toString(seq);
  } else {
    ASSERT_GE(e[1], -pi / 2) << ref::toString(seq);
    ASSERT_LE(e[1], pi / 2) << ref::toString(seq);
  }
  for (int c : {0, 2}) {
    ASSERT_GT(e[c], -pi) << ref::toString(seq);
    ASSERT_LE(e[c], pi) << ref::toString(seq);
  }
}

TEST(Euler, RoundTripAll24ConventionsRandom) {
  Rng rng(802);
  for (const ref::EulerSequence& seq : allSequences()) {
    ErrorStats d, f;
    for (std::size_t i = 0; i < 40'000; ++i) {
      const glm::dquat q = scaledBy(randomUnit(rng), logUniform(rng, 1e-3, 1e3));
      const glm::dvec3 e = ref::toEuler(seq, q);
      checkEulerRange(seq, e);
      d.add(vkrot::test::rotationAngleBetween(ref::fromEuler(seq, e), q), i);
      const glm::quat qf = toFloat(q);
      const glm::vec3 ef = ref::toEuler(seq, qf);
      checkEulerRange(seq, ef);
      f.add(angleBetween(ref::fromEuler(seq, ef), toDouble(qf)), i);
    }
    if (seq.axes == std::array<int, 3>{2, 1, 0} || seq.axes == std::array<int, 3>{2, 0, 2}) {
      report("fromEuler(toEuler(q)) <double> " + ref::toString(seq), d, "rad");
      report("fromEuler(toEuler(q)) <float> " + ref::toString(seq), f, "rad");
    }
    EXPECT_LE(d.max, 1e-12) << ref::toString(seq) << " case " << d.worst;
    EXPECT_LE(f.max, 1e-6) << ref::toString(seq) << " case " << f.worst;
  }
}

TEST(Euler, RoundTripAtAndNearGimbalLock) {
  Rng rng(803);
  ErrorStats atD, atF, nearD, nearF;
  std::size_t index = 0;
  for (const ref::EulerSequence& seq : allSequences()) {
    const std::array<double, 2> limits = isProper(seq) ? std::array<double, 2>{0.0, kPi}
                                                       : std::array<double, 2>{-kPi / 2, kPi / 2};
    for (double limit : limits) {
      const double inward = limit == limits[0] ? 1.0 : -1.0;
      for (int i = 0; i < 5'000; ++i, ++index) {
        const double a = uniform(rng, -kPi, kPi), c = uniform(rng, -kPi, kPi);
        // Exactly at lock: the middle angle comes back at its limit, the third angle as 0.
        const glm::dquat q = ref::fromEuler(seq, glm::dvec3(a, limit, c));
        const glm::dvec3 e = ref::toEuler(seq, q);
        checkEulerRange(seq, e);
        ASSERT_EQ(e[1], limit) << ref::toString(seq) << " " << a << " " << c;
        ASSERT_EQ(e[2], 0.0) << ref::toString(seq);
        atD.add(vkrot::test::rotationAngleBetween(ref::fromEuler(seq, e), q), index);
        const glm::quat qf = toFloat(q);
        const glm::vec3 ef = ref::toEuler(seq, qf);
        checkEulerRange(seq, ef);
        ASSERT_EQ(ef[1], static_cast<float>(limit)) << ref::toString(seq);
        ASSERT_EQ(ef[2], 0.0f) << ref::toString(seq);
        atF.add(angleBetween(ref::fromEuler(seq, ef), toDouble(qf)), index);
        // Within 1e-7 rad of lock (on the valid side) and 1e-9 .. 1e-4 away.
        for (double off : {1e-7, logUniform(rng, 1e-9, 1e-4)}) {
          const glm::dquat qn = ref::fromEuler(seq, glm::dvec3(a, limit + inward * off, c));
          const glm::dvec3 en = ref::toEuler(seq, qn);
          checkEulerRange(seq, en);
          nearD.add(vkrot::test::rotationAngleBetween(ref::fromEuler(seq, en), qn), index);
          const glm::quat qnf = toFloat(qn);
          const glm::vec3 enf = ref::toEuler(seq, qnf);
          checkEulerRange(seq, enf);
          nearF.add(angleBetween(ref::fromEuler(seq, enf), toDouble(qnf)), index);
        }
      }
    }
  }
  report("Euler round trip at gimbal lock <double>, 24 conventions", atD, "rad");
  report("Euler round trip at gimbal lock <float>, 24 conventions", atF, "rad");
  report("Euler round trip 1e-9..1e-4 from lock <double>", nearD, "rad");
  report("Euler round trip 1e-9..1e-4 from lock <float>", nearF, "rad");
  EXPECT_LE(atD.max, 1e-12) << atD.worst;
  EXPECT_LE(nearD.max, 1e-12) << nearD.worst;
  EXPECT_LE(atF.max, 1e-6) << atF.worst;
  EXPECT_LE(nearF.max, 1e-6) << nearF.worst;
}

TEST(Euler, IdentityAndNan) {
  for (const ref::EulerSequence& seq : allSequences()) {
    const glm::dvec3 e = ref::toEuler(seq, ref::quatFromXyzw(0.0, 0.0, 0.0, 1.0));
    EXPECT_LE(vkrot::test::rotationAngleBetween(ref::fromEuler(seq, e), ref::quatFromXyzw(0.0, 0.0, 0.0, 1.0)),
              1e-15);
    if (!isProper(seq)) {
      EXPECT_TRUE(e == glm::dvec3(0.0)) << ref::toString(seq);
    }
    EXPECT_FALSE(allFinite(ref::toEuler(seq, ref::quatFromXyzw(0.0f, 0.0f, 0.0f, 0.0f))));
    EXPECT_FALSE(allFinite(ref::toEuler(seq, ref::quatFromXyzw(kNanF, 0.0f, 0.0f, 1.0f))));
  }
}

// ---------------------------------------------------------------------------------------------
// rotationBetween

// p rotated by q/|q| in long double (a double point, unlike rotateExact).
glm::dvec3 rotateLongDouble(const glm::dquat& q, const glm::dvec3& p) {
  using Real = long double;
  const Real n = std::sqrt(Real(q.x) * q.x + Real(q.y) * q.y + Real(q.z) * q.z + Real(q.w) * q.w);
  const Real x = q.x / n, y = q.y / n, z = q.z / n, w = q.w / n;
  const Real v[3] = {p.x, p.y, p.z};
  const Real m[3][3] = {{1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)},
                        {2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)},
                        {2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)}};
  glm::dvec3 r;
  for (int i = 0; i < 3; ++i) r[i] = static_cast<double>(m[i][0] * v[0] + m[i][1] * v[1] + m[i][2] * v[2]);
  return r;
}

// |q from/|from| q^-1 - to/|to||, in units of eps, for q = rotationBetween(from, to); also
// tracks | |q| - 1 |.
template <class T>
double rotationBetweenError(const glm::vec<3, T>& from, const glm::vec<3, T>& to, double eps, double& normError) {
  const glm::qua<T> q = ref::rotationBetween(from, to);
  const glm::dquat qd = ref::quatFromXyzw<double>(q.x, q.y, q.z, q.w);
  normError = std::max(normError, std::abs(length4(qd) - 1.0) / eps);
  const glm::dvec3 u = glm::normalize(glm::dvec3(from)), v = glm::normalize(glm::dvec3(to));
  return glm::length(rotateLongDouble(qd, u) - v) / eps;
}

TEST(RotationBetween, RandomParallelOppositeAndNearlyOpposite) {
  Rng rng(901);
  ErrorStats f, d;
  double normF = 0, normD = 0;
  for (std::size_t i = 0; i < 500'000; ++i) {
    const glm::dvec3 u = randomDirection(rng) * logUniform(rng, 1e-20, 1e20);
    glm::dvec3 v;  // direction only; scaled below
    switch (i % 5) {
      case 0: v = randomDirection(rng); break;
      case 1: v = u * 3.0; break;                                          // parallel
      case 2: v = -u * 0.5; break;                                         // opposite
      case 3: {                                                            // 1e-8 from opposite
        const glm::dvec3 n = glm::normalize(glm::cross(u, randomDirection(rng)));
        v = -glm::normalize(u) + 1e-8 * n;
        break;
      }
      default: {                                                           // 1e-8 from parallel
        const glm::dvec3 n = glm::normalize(glm::cross(u, randomDirection(rng)));
        v = glm::normalize(u) + 1e-8 * n;
      }
    }
    v = glm::normalize(v) * logUniform(rng, 1e-20, 1e20);
    d.add(rotationBetweenError(u, v, kEpsD, normD), i);
    f.add(rotationBetweenError(glm::vec3(u), glm::vec3(v), kEpsF, normF), i);
  }
  report("rotationBetween<float>: |rotate(q, from) - to| (unit vectors)", f, "eps");
  report("rotationBetween<double>: |rotate(q, from) - to| (unit vectors)", d, "DBL_EPSILON");
  std::cout << "[ measured ] rotationBetween: | |q|-1 | max " << normF << " eps (float), " << normD
            << " DBL_EPSILON (double)" << std::endl;
  EXPECT_LE(f.max, 8.0) << f.worst;
  EXPECT_LE(d.max, 8.0) << d.worst;
  EXPECT_LE(normF, 4.0);
  EXPECT_LE(normD, 4.0);
}

TEST(RotationBetween, SpecialCases) {
  // Parallel: identity. Opposite along each axis: a half turn about a perpendicular axis.
  EXPECT_TRUE(ref::rotationBetween(glm::dvec3(0, 2, 0), glm::dvec3(0, 5, 0)) == ref::quatFromXyzw(0.0, 0.0, 0.0, 1.0));
  for (int axis = 0; axis < 3; ++axis) {
    glm::dvec3 a(0.0);
    a[axis] = 1.0;
    const glm::dquat q = ref::rotationBetween(a, -a * 2.0);
    EXPECT_EQ(q.w, 0.0);
    EXPECT_EQ(q[axis], 0.0);
    EXPECT_NEAR(length4(q), 1.0, 2 * kEpsD);
    EXPECT_LE(glm::length(ref::rotate(q, a) + a), 2 * kEpsD);
  }
  const glm::dquat q = ref::rotationBetween(glm::dvec3(1, 0, 0), glm::dvec3(0, 1, 0));
  EXPECT_NEAR(q.z, std::sqrt(0.5), 1e-16);
  EXPECT_NEAR(q.w, std::sqrt(0.5), 1e-16);
  EXPECT_FALSE(allFinite(ref::rotationBetween(glm::vec3(0.0f), glm::vec3(1.0f, 0.0f, 0.0f))));
  EXPECT_FALSE(allFinite(ref::rotationBetween(glm::vec3(1.0f, 0.0f, 0.0f), glm::vec3(0.0f))));
  EXPECT_FALSE(allFinite(ref::rotationBetween(glm::vec3(kNanF, 0.0f, 0.0f), glm::vec3(1.0f, 0.0f, 0.0f))));
}

// ---------------------------------------------------------------------------------------------
// The test support itself

TEST(DoubleReference, ErrorStatsTreatsNanAsInfinite) {
  ErrorStats s;
  s.add(1.0, 0);
  s.add(std::numeric_limits<double>::quiet_NaN(), 1);
  s.add(2.0, 2);
  EXPECT_EQ(s.max, std::numeric_limits<double>::infinity());
  EXPECT_EQ(s.worst, 1u);
  EXPECT_FALSE(s.max <= 1e300);
  ErrorStats t;
  t.add(3.0, 5);
  t.add(1.0, 6);
  EXPECT_EQ(t.max, 3.0);
  EXPECT_EQ(t.worst, 5u);
  EXPECT_EQ(t.mean(), 2.0);
  EXPECT_EQ(t.summary("eps"), "max 3 eps, mean 2 over 2 cases (worst: case 5)");
}

TEST(DoubleReference, IndependentFormulasAgreeOnKnownValues) {
  const glm::quat rz = ref::fromAxisAngle(glm::vec3(0.0f, 0.0f, 1.0f), 0.5f);
  const glm::dvec3 a = vkrot::test::rotateExact(rz, glm::vec3(1.0f, 0.0f, 0.0f));
  const glm::dvec3 b = vkrot::test::rodriguesExact(glm::dvec3(0, 0, 2), 0.5, glm::vec3(1.0f, 0.0f, 0.0f));
  EXPECT_NEAR(a.x, std::cos(0.5), 1e-7);
  EXPECT_NEAR(b.x, std::cos(0.5), 1e-16);
  EXPECT_NEAR(b.y, std::sin(0.5), 1e-16);
  // rotationAngleBetween: half the rotation angle, sign-insensitive and scale-insensitive.
  const glm::dquat r1 = ref::fromAxisAngle(glm::dvec3(0, 1, 0), 0.3);
  const glm::dquat r2 = ref::fromAxisAngle(glm::dvec3(0, 1, 0), 1.0);
  EXPECT_NEAR(vkrot::test::rotationAngleBetween(r1, r2), 0.35, 1e-15);
  EXPECT_NEAR(vkrot::test::rotationAngleBetween(r1, scaledBy(r2, -4.0)), 0.35, 1e-15);
  EXPECT_NEAR(vkrot::test::rotationAngleBetween(r1, ref::fromAxisAngle(glm::dvec3(0, 1, 0), 0.3 + kPi)), kPi / 2,
              1e-15);
  EXPECT_EQ(vkrot::test::rotationAngleBetween(r1, r1), 0.0);
  // slerpExact: halfway between the identity and 1 rad about y.
  const glm::dquat h = vkrot::test::slerpExact(ref::quatFromXyzw(0.0f, 0.0f, 0.0f, 1.0f), glm::quat(r2), 0.5, true);
  EXPECT_NEAR(vkrot::test::rotationAngleBetween(h, ref::fromAxisAngle(glm::dvec3(0, 1, 0), 0.5)), 0.0, 1e-7);
  const glm::dquat c = vkrot::test::composeExact(glm::quat(r1), glm::quat(r2));
  EXPECT_NEAR(vkrot::test::rotationAngleBetween(c, ref::fromAxisAngle(glm::dvec3(0, 1, 0), 1.3)), 0.0, 2e-7);
}

}  // namespace
