// vkrot::Pose (double, no Vulkan): construction from rotations, matrices and Euler angles with
// the rotation checks, compose / inverse identities, rotation about a centre, interpolation and
// the offset arithmetic for far-from-origin data. Tolerances are in units of DBL_EPSILON times
// the magnitudes involved; comparisons of rotations use the long-double angle of
// tests/support/double_reference.hpp.
#include <array>
#include <cfloat>
#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <glm/common.hpp>

#include "support/double_reference.hpp"
#include "support/random_data.hpp"
#include "vkrot/error.hpp"
#include "vkrot/pose.hpp"

namespace vkrot::test {
namespace {

using ::testing::HasSubstr;

constexpr double kDEps = DBL_EPSILON;
constexpr double kPi = std::numbers::pi;

glm::dquat randomRotation(RandomData& rnd) {
  std::normal_distribution<double> n;
  glm::dvec4 v;
  do v = {n(rnd.engine()), n(rnd.engine()), n(rnd.engine()), n(rnd.engine())};
  while (glm::length(v) < 1e-6);
  v = glm::normalize(v);
  return ref::quatFromXyzw(v.x, v.y, v.z, v.w);
}

Pose randomPose(RandomData& rnd, double tScale = 100) {
  return Pose{randomRotation(rnd), rnd.direction() * rnd.uniform(0, tScale)};
}

// Half the angle of the rotation between a and b (sign-aligned), radians.
double angleBetween(const glm::dquat& a, const glm::dquat& b) {
  return rotationAngleBetween(a, b);
}

// Row-major 3x3 product.
std::array<double, 9> mul3(const std::array<double, 9>& a, const std::array<double, 9>& b) {
  std::array<double, 9> c{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) c[i * 3 + j] += a[i * 3 + k] * b[k * 3 + j];
  return c;
}

std::array<double, 9> rotationPart(const std::array<double, 16>& m) {
  return {m[0], m[1], m[2], m[4], m[5], m[6], m[8], m[9], m[10]};
}

std::array<double, 16> withRotation(const std::array<double, 9>& r, const glm::dvec3& t) {
  return {r[0], r[1], r[2], t.x, r[3], r[4], r[5], t.y, r[6], r[7], r[8], t.z, 0, 0, 0, 1};
}

glm::dvec3 apply4(const std::array<double, 16>& m, const glm::dvec3& p) {
  glm::dvec3 r;
  for (int i = 0; i < 3; ++i)
    r[i] = m[i * 4] * p.x + m[i * 4 + 1] * p.y + m[i * 4 + 2] * p.z + m[i * 4 + 3];
  return r;
}

// Expects fn to throw Error(InvalidArgument) whose message contains every one of `texts`.
template <class Fn>
void expectRejected(Fn&& fn, std::initializer_list<std::string> texts) {
  try {
    fn();
    ADD_FAILURE() << "no vkrot::Error thrown";
  } catch (const Error& e) {
    EXPECT_EQ(static_cast<int>(e.kind()), static_cast<int>(Error::Kind::InvalidArgument));
    for (const auto& t : texts) EXPECT_THAT(e.what(), HasSubstr(t));
  }
}

// ------------------------------------------------------------------ construction

TEST(Pose, IdentityDoesNothing) {
  const Pose id = Pose::identity();
  const glm::dvec3 p(1.25, -3e6, 7e-9);
  EXPECT_EQ(id.apply(p), p);
  EXPECT_EQ(id.rotate(p), p);
  const auto m = id.toMatrix();
  for (int i = 0; i < 16; ++i) EXPECT_EQ(m[std::size_t(i)], (i % 5 == 0) ? 1.0 : 0.0) << i;
  EXPECT_EQ(Pose{}.rotation, id.rotation);
}

TEST(Pose, FromRotationNormalisesAndChecks) {
  const Pose p = Pose::fromRotation(ref::quatFromWxyz(2.0, 0.0, 0.0, 2.0), glm::dvec3(1, 2, 3));
  EXPECT_NEAR(p.rotation.w, std::sqrt(0.5), kDEps);
  EXPECT_NEAR(p.rotation.z, std::sqrt(0.5), kDEps);
  EXPECT_EQ(p.translation, glm::dvec3(1, 2, 3));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  expectRejected([] { Pose::fromRotation(ref::quatFromWxyz(0.0, 0.0, 0.0, 0.0)); },
                 {"Pose::fromRotation: the rotation is zero (0, 0, 0, 0)"});
  expectRejected([&] { Pose::fromRotation(ref::quatFromWxyz(1.0, nan, 0.0, 0.0)); },
                 {"Pose::fromRotation: the rotation has a non-finite component"});
  expectRejected(
      [&] { Pose::fromRotation(ref::quatFromWxyz(1.0, 0.0, 0.0, 0.0), glm::dvec3(0, nan, 0)); },
      {"Pose::fromRotation: the translation has a non-finite component"});
}

// ------------------------------------------------------------------ matrices

TEST(PoseMatrix, RoundTrips) {
  RandomData rnd(2101);
  double worstAngle = 0, worstAction = 0;
  for (int k = 0; k < 100000; ++k) {
    const Pose pose = randomPose(rnd, 1e4);
    const auto m = pose.toMatrix();
    const Pose back = Pose::fromMatrix(m);
    worstAngle = std::max(worstAngle, angleBetween(back.rotation, pose.rotation));
    EXPECT_EQ(back.translation, pose.translation);
    EXPECT_GE(back.rotation.w, 0.0) << "fromMatrix gives w >= 0";
    // The 3x3 form gives the same rotation and no translation.
    const auto r = rotationPart(m);
    const Pose back3 = Pose::fromMatrix(r);
    EXPECT_EQ(back3.rotation, back.rotation);
    EXPECT_EQ(back3.translation, glm::dvec3(0.0));
    // The matrix acts as the pose.
    const glm::dvec3 p = rnd.direction() * rnd.uniform(0, 1e3);
    worstAction = std::max(worstAction, glm::length(apply4(m, p) - pose.apply(p)) /
                                            (glm::length(p) + glm::length(pose.translation)));
    // Matrix -> pose -> matrix.
    const auto m2 = back.toMatrix();
    for (std::size_t i = 0; i < 16; ++i)
      ASSERT_NEAR(m2[i], m[i], 8 * kDEps * (i % 4 == 3 ? 1e4 : 1)) << i;
  }
  std::printf(
      "[ measured ] pose -> matrix -> pose: rotation angle max %.3g rad; matrix vs pose "
      "action max %.3g (|p| + |t|)\n",
      worstAngle, worstAction);
  EXPECT_LE(worstAngle, 4 * kDEps);
  EXPECT_LE(worstAction, 8 * kDEps);
}

TEST(PoseMatrix, NearlyOrthonormalIsAcceptedAndActsAlike) {
  // Perturbing each element by up to delta keeps R^T R - I within ~2.5 delta; the pose then
  // moves points within a few delta |p| of the matrix's own action.
  RandomData rnd(2102);
  const double delta = 2e-7;
  double worst = 0;
  for (int k = 0; k < 20000; ++k) {
    const Pose pose = randomPose(rnd);
    auto m = pose.toMatrix();
    for (std::size_t i : {0u, 1u, 2u, 4u, 5u, 6u, 8u, 9u, 10u}) m[i] += rnd.uniform(-delta, delta);
    const Pose back = Pose::fromMatrix(m);
    const glm::dvec3 p = rnd.direction() * 10.0;
    worst = std::max(worst, glm::length(back.apply(p) - apply4(m, p)) / (delta * 10.0));
  }
  std::printf(
      "[ measured ] matrix perturbed by <= %.3g per element: pose vs matrix action max "
      "%.3g delta |p|\n",
      delta, worst);
  EXPECT_LE(worst, 6.0);
}

TEST(PoseMatrix, NonRotationsAreRejectedSayingWhy) {
  RandomData rnd(2103);
  const auto r = rotationPart(Pose{randomRotation(rnd), glm::dvec3(0.0)}.toMatrix());
  const glm::dvec3 t(1, 2, 3);
  auto scaled = r;
  for (auto& x : scaled) x *= 2;
  expectRejected(
      [&] { Pose::fromMatrix(scaled); },
      {"Pose::fromMatrix: the rotation part is not orthonormal: max |(R^T R - I)_ij| = 3 "
       "(tolerance 1e-06); column ",
       " has length 2 (a scale?)"});
  auto slightly = r;
  for (auto& x : slightly) x *= 1.001;
  expectRejected([&] { Pose::fromMatrix(withRotation(slightly, t)); },
                 {"= 0.002 (tolerance 1e-06)"});
  const auto sheared = mul3(r, {1, 0.1, 0, 0, 1, 0, 0, 0, 1});
  expectRejected([&] { Pose::fromMatrix(withRotation(sheared, t)); },
                 {"not orthonormal: max |(R^T R - I)_ij| = 0.1 ",
                  "columns 0 and 1 are not perpendicular (a shear?)"});
  const auto reflected = mul3({1, 0, 0, 0, 1, 0, 0, 0, -1}, r);
  expectRejected([&] { Pose::fromMatrix(reflected); },
                 {"the rotation part has determinant -1, off by 2 from +1 (tolerance 1e-06); a "
                  "reflection is not a rotation"});
  auto perspective = withRotation(r, t);
  perspective[14] = 0.5;
  expectRejected(
      [&] { Pose::fromMatrix(perspective); },
      {"the last row is (0, 0, 0.5, 1), not (0, 0, 0, 1): off by 0.5 (tolerance 1e-06)"});
  auto homogeneous = withRotation(r, t);
  homogeneous[15] = 2;
  expectRejected([&] { Pose::fromMatrix(homogeneous); },
                 {"the last row is (0, 0, 0, 2)", "off by 1"});
  auto bad = withRotation(r, t);
  bad[6] = std::numeric_limits<double>::quiet_NaN();
  expectRejected([&] { Pose::fromMatrix(bad); }, {"element (row 1, column 2) is not finite"});
  bad = withRotation(r, t);
  bad[7] = std::numeric_limits<double>::infinity();
  expectRejected([&] { Pose::fromMatrix(bad); }, {"element (row 1, column 3) is not finite"});
  const std::vector<double> twelve(12, 0.0);
  expectRejected([&] { Pose::fromMatrix(twelve); },
                 {"expected 9 (3x3) or 16 (4x4) row-major values, got 12"});
  // The tolerance is the caller's: 1e-5 off is rejected by default and accepted with 1e-4.
  auto off = r;
  off[0] += 1e-5;
  expectRejected([&] { Pose::fromMatrix(off); }, {"not orthonormal"});
  EXPECT_NO_THROW(Pose::fromMatrix(off, 1e-4));
}

// ------------------------------------------------------------------ centre, compose, inverse

TEST(Pose, AboutCenterKeepsTheCentreFixed) {
  RandomData rnd(2201);
  for (int k = 0; k < 10000; ++k) {
    const glm::dquat q = randomRotation(rnd);
    const glm::dvec3 c = rnd.direction() * rnd.logUniform(1e-3, 4e6);
    const Pose pose = Pose::aboutCenter(q, c);
    EXPECT_LE(glm::length(pose.apply(c) - c), 8 * kDEps * glm::length(c)) << k;
    // Other points turn about c: p' - c = R (p - c).
    const glm::dvec3 v = rnd.direction() * 5.0;
    EXPECT_LE(glm::length(pose.apply(c + v) - c - ref::rotate(q, v)),
              16 * kDEps * glm::length(c) + 1e-14)
        << k;
  }
  expectRejected(
      [] { Pose::aboutCenter(ref::quatFromWxyz(1.0, 0.0, 0.0, 0.0), glm::dvec3(INFINITY, 0, 0)); },
      {"Pose::aboutCenter: the center has a non-finite component"});
}

TEST(Pose, ComposeAppliesTheRightOneFirst) {
  const double h = std::sqrt(0.5);
  const Pose turn{ref::quatFromWxyz(h, 0.0, 0.0, h), glm::dvec3(0.0)};  // 90 degrees about z
  const Pose shift{ref::quatFromWxyz(1.0, 0.0, 0.0, 0.0), glm::dvec3(1, 0, 0)};
  const glm::dvec3 a = compose(turn, shift).apply(glm::dvec3(0.0));  // shift, then turn
  const glm::dvec3 b = compose(shift, turn).apply(glm::dvec3(0.0));  // turn, then shift
  EXPECT_LE(glm::length(a - glm::dvec3(0, 1, 0)), 2 * kDEps);
  EXPECT_LE(glm::length(b - glm::dvec3(1, 0, 0)), 2 * kDEps);
}

TEST(Pose, ComposeAndInverseIdentities) {
  RandomData rnd(2202);
  double worstPoint = 0, worstIdentityAngle = 0, worstIdentityT = 0, worstAssoc = 0;
  for (int k = 0; k < 100000; ++k) {
    const Pose a = randomPose(rnd), b = randomPose(rnd), c = randomPose(rnd);
    const glm::dvec3 p = rnd.direction() * rnd.uniform(0, 100);
    const double scale = glm::length(p) + glm::length(a.translation) + glm::length(b.translation) +
                         glm::length(c.translation);
    worstPoint =
        std::max(worstPoint, glm::length(compose(a, b).apply(p) - a.apply(b.apply(p))) / scale);
    const Pose ab_c = compose(compose(a, b), c), a_bc = compose(a, compose(b, c));
    worstAssoc = std::max({worstAssoc, angleBetween(ab_c.rotation, a_bc.rotation),
                           glm::length(ab_c.translation - a_bc.translation) / scale});
    for (const Pose& id : {compose(a, a.inverse()), compose(a.inverse(), a)}) {
      worstIdentityAngle =
          std::max(worstIdentityAngle, angleBetween(id.rotation, Pose::identity().rotation));
      worstIdentityT =
          std::max(worstIdentityT, glm::length(id.translation) / glm::length(a.translation));
    }
    const Pose twice = a.inverse().inverse();
    EXPECT_LE(angleBetween(twice.rotation, a.rotation), 4 * kDEps);
    EXPECT_LE(glm::length(twice.translation - a.translation),
              8 * kDEps * glm::length(a.translation));
    EXPECT_LE(glm::length(a.inverse().apply(a.apply(p)) - p), 8 * kDEps * scale);
    const Pose left = compose(Pose::identity(), a), right = compose(a, Pose::identity());
    EXPECT_LE(angleBetween(left.rotation, a.rotation), 2 * kDEps);
    EXPECT_EQ(right.translation, a.translation);
  }
  std::printf(
      "[ measured ] compose/inverse over 1e5 random poses: (a.b)(p) vs a(b(p)) max %.3g; "
      "associativity max %.3g; a.a^-1 rotation max %.3g rad, translation max %.3g |t| "
      "(units: |p| + sum |t|, rad)\n",
      worstPoint, worstAssoc, worstIdentityAngle, worstIdentityT);
  EXPECT_LE(worstPoint, 8 * kDEps);
  EXPECT_LE(worstAssoc, 8 * kDEps);
  EXPECT_LE(worstIdentityAngle, 4 * kDEps);
  EXPECT_LE(worstIdentityT, 8 * kDEps);
}

// ------------------------------------------------------------------ Euler angles

std::array<double, 9> elementary(int axis, double a) {
  const double c = std::cos(a), s = std::sin(a);
  switch (axis) {
    case 0: return {1, 0, 0, 0, c, -s, 0, s, c};
    case 1: return {c, 0, s, 0, 1, 0, -s, 0, c};
    default: return {c, -s, 0, s, c, 0, 0, 0, 1};
  }
}

TEST(PoseEuler, MatchesTheMatrixProducts) {
  RandomData rnd(2301);
  ref::EulerSequence zyx, xyzExtrinsic, zxz;
  ASSERT_TRUE(ref::parseEulerSequence("zyx", true, zyx));
  ASSERT_TRUE(ref::parseEulerSequence("xyz", false, xyzExtrinsic));
  ASSERT_TRUE(ref::parseEulerSequence("zxz", true, zxz));
  for (int k = 0; k < 10000; ++k) {
    const double yaw = rnd.uniform(-kPi, kPi), pitch = rnd.uniform(-kPi / 2, kPi / 2),
                 roll = rnd.uniform(-kPi, kPi);
    const glm::dvec3 t = rnd.direction() * 7.0;
    // Intrinsic zyx (yaw, pitch, roll) and extrinsic xyz (roll, pitch, yaw): R = Rz Ry Rx.
    const auto want =
        withRotation(mul3(mul3(elementary(2, yaw), elementary(1, pitch)), elementary(0, roll)), t);
    for (const Pose& pose : {Pose::fromEuler(zyx, glm::dvec3(yaw, pitch, roll), t),
                             Pose::fromEuler(xyzExtrinsic, glm::dvec3(roll, pitch, yaw), t)}) {
      const auto m = pose.toMatrix();
      for (std::size_t i = 0; i < 16; ++i) ASSERT_NEAR(m[i], want[i], 8 * kDEps * 7) << i;
    }
    // Proper Euler zxz: R = Rz(a) Rx(b) Rz(c).
    const double a = rnd.uniform(-kPi, kPi), b = rnd.uniform(0, kPi), c = rnd.uniform(-kPi, kPi);
    const auto want2 = mul3(mul3(elementary(2, a), elementary(0, b)), elementary(2, c));
    const auto m2 = rotationPart(Pose::fromEuler(zxz, glm::dvec3(a, b, c)).toMatrix());
    for (std::size_t i = 0; i < 9; ++i) ASSERT_NEAR(m2[i], want2[i], 8 * kDEps) << i;
    // Angles -> pose -> angles -> pose is the same rotation.
    const Pose pose = Pose::fromEuler(zyx, glm::dvec3(yaw, pitch, roll));
    const Pose again = Pose::fromEuler(zyx, ref::toEuler(zyx, pose.rotation));
    ASSERT_LE(angleBetween(pose.rotation, again.rotation), 8 * kDEps);
  }
  expectRejected([&] { Pose::fromEuler(zyx, glm::dvec3(NAN, 0, 0)); },
                 {"Pose::fromEuler: the angles have"});
}

// ------------------------------------------------------------------ interpolation

TEST(PoseInterpolate, EndpointsMidpointShortestPathAndExtrapolation) {
  RandomData rnd(2401);
  for (int k = 0; k < 10000; ++k) {
    const Pose a = randomPose(rnd);
    const double angle = rnd.uniform(1e-6, kPi - 1e-3);
    const Pose b{ref::multiply(a.rotation, ref::fromAxisAngle(rnd.direction(), angle)),
                 rnd.direction() * 50.0};
    const Pose at0 = interpolate(a, b, 0), at1 = interpolate(a, b, 1);
    EXPECT_LE(angleBetween(at0.rotation, a.rotation), 4 * kDEps);
    EXPECT_LE(angleBetween(at1.rotation, b.rotation), 4 * kDEps);
    EXPECT_EQ(at0.translation, a.translation);
    EXPECT_LE(glm::length(at1.translation - b.translation), 4 * kDEps * 100);
    // The rotation angle from a grows linearly in s (half at 0.5, -0.25 and twice beyond).
    for (double s : {0.5, -0.25, 2.0}) {
      const Pose m = interpolate(a, b, s);
      const double turned = 2 * angleBetween(m.rotation, a.rotation);
      const double want = std::abs(s) * angle;
      if (want < kPi - 1e-3) {
        EXPECT_NEAR(turned, want, 1e-12) << "s = " << s;
      }
      const glm::dvec3 tWant = a.translation + s * (b.translation - a.translation);
      EXPECT_LE(glm::length(m.translation - tWant), 4 * kDEps * 200);
      // The same rotation written as -q takes the same (shortest) path.
      const Pose flipped = interpolate(a, Pose{-b.rotation, b.translation}, s);
      EXPECT_LE(angleBetween(flipped.rotation, m.rotation), 8 * kDEps);
      // Agrees with the independent long-double slerp.
      EXPECT_LE(angleBetween(m.rotation, slerpExact(a.rotation, b.rotation, s, true)), 8 * kDEps);
    }
  }
}

// ------------------------------------------------------------------ offsets

TEST(PoseOffset, ShiftedArithmeticEqualsThePose) {
  // p = o + r: pose.apply(p) == outputOffset + local.apply(r), in double, for map coordinates.
  RandomData rnd(2501);
  for (int k = 0; k < 10000; ++k) {
    const Pose pose{randomRotation(rnd), rnd.direction() * 3e6};
    const glm::dvec3 o = glm::dvec3(4e6, -4e6, 100) + rnd.direction() * 1e5;
    const glm::dvec3 r = rnd.direction() * rnd.uniform(0, 300);
    const glm::dvec3 want = pose.apply(o + r);
    const OffsetPose one = pose.offsetFor(o);
    EXPECT_EQ(one.local.translation, glm::dvec3(0.0));
    EXPECT_LE(angleBetween(one.local.rotation, pose.rotation), kDEps);
    EXPECT_LE(glm::length(one.outputOffset + one.local.apply(r) - want), 1e-8);
    const glm::dvec3 keep = glm::round(o);  // results near the input's own origin
    const OffsetPose two = pose.offsetFor(o, keep);
    EXPECT_EQ(two.outputOffset, keep);
    EXPECT_LE(glm::length(two.outputOffset + two.local.apply(r) - want), 1e-8);
  }
  expectRejected([] { Pose::identity().offsetFor(glm::dvec3(NAN, 0, 0)); },
                 {"Pose::offsetFor: the input offset has a non-finite component"});
  expectRejected([] { Pose::identity().offsetFor(glm::dvec3(0.0), glm::dvec3(0, 0, INFINITY)); },
                 {"Pose::offsetFor: the output offset has a non-finite component"});
}

}  // namespace
}  // namespace vkrot::test
