// The batched conversions and element-wise operations (vkrot/convert.hpp) on every backend
// (Vulkan on lavapipe, CpuFast, Cpu) against the long-double oracle (support/convert_oracle.hpp):
// 2^20 seeded random cases per function (2^16 on Cpu, the scalar reference, which the CpuFast
// path follows or, for the four SIMD conversions, takes the methods of), plus edge cases (angles at 0 and pi, traces of every sign, scaled and perturbed
// matrices, gimbal lock in all 24 Euler conventions, opposite vectors). Each check prints its
// measured maximum ("[ measured ]") and asserts the bound vkrot/convert.hpp states.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iterator>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "support/convert_oracle.hpp"
#include "support/gpu_environment.hpp"
#include "vkrot/convert.hpp"
#include "vkrot/engine.hpp"

namespace vkrot::test {
namespace {

using oracle::L;
constexpr float kEps = std::numeric_limits<float>::epsilon();
constexpr double kPi = 3.14159265358979323846;

class Convert : public BackendTest {
 protected:
  std::size_t batch() const { return GetParam() == Backend::Cpu ? std::size_t(1) << 16 : std::size_t(1) << 20; }
  std::string label(const std::string& what) const { return std::string(toString(GetParam())) + " " + what; }
};
INSTANTIATE_TEST_SUITE_P(Backends, Convert, ::testing::Values(Backend::Vulkan, Backend::CpuFast, Backend::Cpu),
                         backendName);

// Maximum of an error (NaN counts as +Inf), with the worst index.
struct Max {
  double value = 0;
  std::size_t worst = 0;
  void add(long double e, std::size_t i) {
    const double d = std::isnan(static_cast<double>(e)) ? INFINITY : static_cast<double>(e);
    if (d > value) value = d, worst = i;
  }
};
void report(const std::string& what, const Max& m, double bound) {
  std::printf("[ measured ] %-58s max %.3g (bound %.3g) at %zu\n", what.c_str(), m.value, bound, m.worst);
  EXPECT_LE(m.value, bound) << what << " at element " << m.worst;
}

// Uniform random unit quaternions (xyzw floats), with edge cases first: the identity, 180°
// turns about axes and diagonals, angles near 0 and near pi, and a non-unit scale.
std::vector<float> quaternions(std::size_t n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g;
  std::vector<float> q;
  const auto push = [&](double x, double y, double z, double w) {
    const double s = std::sqrt(x * x + y * y + z * z + w * w);
    q.insert(q.end(), {float(x / s), float(y / s), float(z / s), float(w / s)});
  };
  push(0, 0, 0, 1), push(1, 0, 0, 0), push(0, 1, 0, 0), push(0, 0, 1, 0), push(1, 1, 0, 0), push(1, 1, 1, 0);
  push(0, 0, 0, -1), push(-1, 0, 0, 0);
  for (double a : {1e-30, 1e-20, 1e-10, 1e-7, 1e-4, 1e-2}) {
    push(a, 0, 0, 1), push(a, -a, 2 * a, 1), push(1, a, 0, 0), push(1, 0.3, 0.2, a), push(0.3, 1, 0.2, -a);
  }
  q.insert(q.end(), {3e-3f, -2e-3f, 1e-3f, 5e-3f});  // non-unit
  q.insert(q.end(), {300.0f, 200.0f, -100.0f, 50.0f});
  while (q.size() < 4 * n) push(g(rng), g(rng), g(rng), g(rng));
  q.resize(4 * n);
  return q;
}

TEST_P(Convert, QuatToMatrix) {
  const auto q = quaternions(batch(), 11);
  const std::size_t n = q.size() / 4;
  std::vector<float> m(9 * n);
  engine().convert({RotationFormat::QuatXyzw}, q, {RotationFormat::Matrix}, m);
  Max e;
  for (std::size_t i = 0; i < n; ++i) {
    const oracle::M x = oracle::matrix(oracle::of(&q[4 * i]));
    for (int k = 0; k < 9; ++k) e.add(std::abs(m[9 * i + k] - x[k]), i);
  }
  report(label("quat -> matrix, per entry"), e, 5 * kEps);
  // wxyz in gives the same bits
  std::vector<float> w(q.size()), m2(m.size());
  for (std::size_t i = 0; i < n; ++i) {
    w[4 * i] = q[4 * i + 3];
    for (int k = 0; k < 3; ++k) w[4 * i + 1 + k] = q[4 * i + k];
  }
  engine().convert({RotationFormat::QuatWxyz}, w, {RotationFormat::Matrix}, m2);
  EXPECT_EQ(m, m2);
}

// Matrices: float-rounded rotation matrices (every trace), scaled ones, perturbed ones.
TEST_P(Convert, MatrixToQuat) {
  const auto q = quaternions(batch(), 12);
  const std::size_t n = q.size() / 4;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> noise(-1.0, 1.0);
  std::vector<float> m(9 * n);
  for (std::size_t i = 0; i < n; ++i) {
    const oracle::M x = oracle::matrix(oracle::of(&q[4 * i]));
    // every 8th: scaled by 1e-3 .. 1e3; every 8th + 1: perturbed by up to 1e-2 per entry
    const double scale = i % 8 == 0 ? std::pow(10.0, 6.0 * (double(i % 7) / 6.0) - 3.0) : 1.0;
    for (int k = 0; k < 9; ++k) {
      const double p = i % 8 == 1 ? 1e-2 * noise(rng) : 0.0;
      m[9 * i + k] = static_cast<float>((static_cast<double>(x[k]) + p) * scale);
    }
  }
  std::vector<float> out(4 * n);
  engine().convert({RotationFormat::Matrix}, m, {RotationFormat::QuatXyzw}, out);
  Max exact, perturbed, sign;
  for (std::size_t i = 0; i < n; ++i) {
    const oracle::Q want = oracle::quatOfMatrix(&m[9 * i]);
    (i % 8 == 1 ? perturbed : exact).add(oracle::rotationError(oracle::of(&out[4 * i]), want), i);
    sign.add(out[4 * i + 3] < 0 ? 1 : 0, i);
  }
  report(label("matrix -> quat, rotation err (rounded, scaled)"), exact, 1.2e-6);
  report(label("matrix -> quat, rotation err (perturbed 1e-2)"), perturbed, 1.2e-6);
  EXPECT_EQ(sign.value, 0) << "w < 0 at " << sign.worst;
}

TEST_P(Convert, RotVec) {
  const auto q = quaternions(batch(), 13);
  const std::size_t n = q.size() / 4;
  std::vector<float> r(3 * n), back(4 * n);
  engine().convert({RotationFormat::QuatXyzw}, q, {RotationFormat::RotVec}, r);
  Max e;
  for (std::size_t i = 0; i < n; ++i) {
    const auto want = oracle::rotVec(oracle::of(&q[4 * i]));
    const L a = std::sqrt(want[0] * want[0] + want[1] * want[1] + want[2] * want[2]);
    for (int k = 0; k < 3; ++k) e.add(std::abs(r[3 * i + k] - want[k]) / std::max<L>(1, a), i);
  }
  report(label("quat -> rotvec, per component / max(1, angle)"), e, 4 * kEps);
  // rotation vectors of lengths 0 .. 2 pi, small ones included
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g;
  std::uniform_real_distribution<double> len(0.0, 2 * kPi);
  for (std::size_t i = 0; i < n; ++i) {
    const double x = g(rng), y = g(rng), z = g(rng);
    const double s = (i < 64 ? std::pow(10.0, -double(i % 32)) : len(rng)) / std::sqrt(x * x + y * y + z * z);
    r[3 * i] = float(x * s), r[3 * i + 1] = float(y * s), r[3 * i + 2] = float(z * s);
  }
  r[0] = r[1] = r[2] = 0.0f;
  engine().convert({RotationFormat::RotVec}, r, {RotationFormat::QuatXyzw}, back);
  Max f;
  for (std::size_t i = 0; i < n; ++i) {
    f.add(oracle::rotationError(oracle::of(&back[4 * i]), oracle::fromRotVec(r[3 * i], r[3 * i + 1], r[3 * i + 2])), i);
  }
  report(label("rotvec -> quat, rotation err (|r| <= 2 pi)"), f, 1.2e-6);
}

TEST_P(Convert, AxisAngle) {
  const auto q = quaternions(batch(), 14);
  const std::size_t n = q.size() / 4;
  std::vector<float> aa(4 * n), back(4 * n);
  engine().convert({RotationFormat::QuatXyzw}, q, {RotationFormat::AxisAngle}, aa);
  Max angle, rot;
  for (std::size_t i = 0; i < n; ++i) {
    const oracle::Q want = oracle::of(&q[4 * i]);
    angle.add(std::abs(aa[4 * i + 3] - oracle::angleOf(want)), i);
    rot.add(oracle::rotationError(oracle::fromAxisAngle(aa[4 * i], aa[4 * i + 1], aa[4 * i + 2], aa[4 * i + 3]), want), i);
  }
  report(label("quat -> axis-angle, angle"), angle, 3 * kEps * kPi);
  report(label("quat -> axis-angle, rotation err of (axis, angle)"), rot, 1e-6);
  EXPECT_EQ(aa[0], 1.0f);  // the identity: axis (1, 0, 0), angle 0
  EXPECT_EQ(aa[3], 0.0f);
  engine().convert({RotationFormat::AxisAngle}, aa, {RotationFormat::QuatXyzw}, back);
  Max f;
  for (std::size_t i = 0; i < n; ++i) {
    f.add(oracle::rotationError(oracle::of(&back[4 * i]),
                                oracle::fromAxisAngle(aa[4 * i], aa[4 * i + 1], aa[4 * i + 2], aa[4 * i + 3])),
          i);
  }
  report(label("axis-angle -> quat, rotation err"), f, 6e-7);
  // degrees both ways
  RotationLayout deg{RotationFormat::AxisAngle, {}, true};
  std::vector<float> d(4 * n);
  engine().convert({RotationFormat::QuatXyzw}, q, deg, d);
  for (std::size_t i = 0; i < n; i += 997) EXPECT_NEAR(d[4 * i + 3], aa[4 * i + 3] * 180.0 / kPi, 2e-4) << i;
}

const std::vector<std::string> kSequences{"xyz", "xzy", "yxz", "yzx", "zxy", "zyx",
                                          "xyx", "xzx", "yxy", "yzy", "zxz", "zyz"};

TEST_P(Convert, EulerAllSequences) {
  const std::size_t per = std::max<std::size_t>(batch() / 24, 4096);
  Max toRot, fromRot, range;
  std::size_t lockedSeen = 0;
  for (std::size_t s = 0; s < 24; ++s) {
    ref::EulerSequence seq;
    ASSERT_TRUE(ref::parseEulerSequence(kSequences[s % 12], s < 12, seq));
    const bool proper = seq.axes[0] == seq.axes[2];
    auto q = quaternions(per, 100 + unsigned(s));
    // gimbal-lock cases: middle angle exactly at its limits (as the oracle rounds them)
    const L limits[2] = {proper ? L(0) : oracle::kPi / 2, proper ? oracle::kPi : -oracle::kPi / 2};
    for (std::size_t c = 0; c < 64; ++c) {
      const oracle::Q g = oracle::unit(oracle::fromEuler(seq, 0.1L * L(c) - 3, limits[c % 2], 0.05L * L(c)));
      q.insert(q.end(), {float(g.x), float(g.y), float(g.z), float(g.w)});
    }
    const std::size_t n = q.size() / 4;
    std::vector<float> e(3 * n), back(4 * n);
    std::vector<std::uint32_t> flags(n, 7u);
    const RotationLayout layout{RotationFormat::Euler, seq, false};
    engine().convert({RotationFormat::QuatXyzw}, q, layout, e, flags);
    for (std::size_t i = 0; i < n; ++i) {
      const float* a = &e[3 * i];
      toRot.add(oracle::rotationError(oracle::fromEuler(seq, a[0], a[1], a[2]), oracle::of(&q[4 * i])), i);
      const double lo = proper ? 0.0 : -kPi / 2, hi = proper ? kPi : kPi / 2;
      range.add(std::max({0.0, lo - a[1] - 1e-6, a[1] - hi - 1e-6, std::abs(a[0]) - kPi - 1e-6,
                          std::abs(a[2]) - kPi - 1e-6}),
                i);
      ASSERT_LE(flags[i], 1u) << i;
      if (flags[i]) {
        ++lockedSeen;
        EXPECT_EQ(a[2], 0.0f) << toString(seq) << " element " << i;
      }
      if (i >= n - 64) {
        EXPECT_EQ(flags[i], 1u) << toString(seq) << " gimbal case " << i - (n - 64);
      }
    }
    // Euler -> quaternion from random angles
    std::mt19937_64 rng(200 + s);
    std::uniform_real_distribution<float> ang(-float(kPi), float(kPi));
    for (float& a : e) a = ang(rng);
    engine().convert(layout, e, {RotationFormat::QuatXyzw}, back);
    for (std::size_t i = 0; i < n; ++i) {
      fromRot.add(oracle::rotationError(oracle::of(&back[4 * i]), oracle::fromEuler(seq, e[3 * i], e[3 * i + 1], e[3 * i + 2])), i);
    }
  }
  EXPECT_GE(lockedSeen, 24u * 64u);
  report(label("quat -> Euler (24 conventions), rotation err"), toRot, 1.5e-6);
  report(label("quat -> Euler, angles outside their ranges"), range, 0.0);
  report(label("Euler -> quat (24 conventions), rotation err"), fromRot, 6e-7);
}

TEST_P(Convert, EulerDegreesMatchRadians) {
  ref::EulerSequence seq;
  ASSERT_TRUE(ref::parseEulerSequence("zyx", true, seq));
  const auto q = quaternions(4096, 15);
  std::vector<float> rad(3 * 4096), deg(3 * 4096);
  engine().convert({RotationFormat::QuatXyzw}, q, {RotationFormat::Euler, seq, false}, rad);
  engine().convert({RotationFormat::QuatXyzw}, q, {RotationFormat::Euler, seq, true}, deg);
  for (std::size_t k = 0; k < rad.size(); ++k) EXPECT_NEAR(deg[k], rad[k] * 180.0 / kPi, 1e-4) << k;
}

TEST_P(Convert, NormalizeConjugateInverse) {
  auto q = quaternions(batch(), 16);
  for (std::size_t i = 0; i < q.size(); i += 12) q[i] *= 3.0f;  // non-unit
  const std::size_t n = q.size() / 4;
  const std::span<const glm::quat> in(reinterpret_cast<const glm::quat*>(q.data()), n);
  std::vector<glm::quat> nq(n), cq(n), iq(n);
  engine().normalize(in, nq);
  engine().conjugate(in, cq);
  engine().inverse(in, iq);
  Max en, ec, ei;
  for (std::size_t i = 0; i < n; ++i) {
    const oracle::Q x = oracle::of(&q[4 * i]);
    const oracle::Q u = oracle::unit(x);
    const L n2 = oracle::dot(x, x);
    const L want[3][4] = {{u.x, u.y, u.z, u.w}, {-x.x, -x.y, -x.z, x.w}, {-x.x / n2, -x.y / n2, -x.z / n2, x.w / n2}};
    const glm::quat* got[3] = {&nq[i], &cq[i], &iq[i]};
    Max* err[3] = {&en, &ec, &ei};
    for (int o = 0; o < 3; ++o) {
      const float g[4] = {got[o]->x, got[o]->y, got[o]->z, got[o]->w};
      const L scale = o == 0 ? 1 : (o == 1 ? std::sqrt(n2) : 1 / std::sqrt(n2));
      for (int k = 0; k < 4; ++k) err[o]->add(std::abs(g[k] - want[o][k]) / scale, i);
    }
  }
  report(label("normalize, per component"), en, 2 * kEps);
  report(label("conjugate, per component / |q|"), ec, 0.0);
  report(label("inverse, per component * |q|"), ei, 3 * kEps);
  // in place
  std::vector<glm::quat> inplace(in.begin(), in.end());
  engine().normalize(inplace, inplace);
  EXPECT_EQ(0, std::memcmp(inplace.data(), nq.data(), n * sizeof(glm::quat)));
}

TEST_P(Convert, AngleBetween) {
  const auto qa = quaternions(batch(), 17);
  auto qb = quaternions(batch(), 18);
  const std::size_t n = qa.size() / 4;
  // edge cases: equal, negated, 180° apart, tiny angles
  for (std::size_t i = 0; i < 64; ++i) {
    for (int k = 0; k < 4; ++k) qb[4 * i + k] = (i % 2 ? -1.0f : 1.0f) * qa[4 * i + k];
  }
  const std::span<const glm::quat> a(reinterpret_cast<const glm::quat*>(qa.data()), n);
  const std::span<const glm::quat> b(reinterpret_cast<const glm::quat*>(qb.data()), n);
  std::vector<float> out(n);
  engine().angleBetween(a, b, out);
  Max e;
  for (std::size_t i = 0; i < n; ++i) {
    e.add(std::abs(out[i] - oracle::rotationError(oracle::of(&qa[4 * i]), oracle::of(&qb[4 * i]))), i);
  }
  report(label("angleBetween, absolute (rad)"), e, 8 * kEps);
  for (std::size_t i = 0; i < 64; ++i) EXPECT_LE(out[i], 4 * kEps) << i;
}

TEST_P(Convert, RotationBetween) {
  const std::size_t n = batch();
  std::mt19937_64 rng(19);
  std::normal_distribution<float> g;
  std::vector<glm::vec3> u(n), v(n);
  for (std::size_t i = 0; i < n; ++i) {
    u[i] = {g(rng), g(rng), g(rng)};
    v[i] = {g(rng), g(rng), g(rng)};
  }
  // parallel, opposite, nearly opposite, axis-aligned opposite, different lengths
  const glm::vec3 edge[][2] = {{{1, 0, 0}, {-1, 0, 0}}, {{0, 1, 0}, {0, -1, 0}}, {{0, 0, 1}, {0, 0, -2}},
                               {{1, 2, 3}, {-2, -4, -6}}, {{1, 2, 3}, {3, 6, 9}}, {{1, 0, 0}, {1, 0, 0}},
                               {{1, 0, 0}, {-1, 1e-4f, 0}}, {{1, 0, 0}, {-1, 1e-7f, 0}}, {{1e-20f, 0, 0}, {0, 1e20f, 0}}};
  for (std::size_t k = 0; k < std::size(edge); ++k) u[k] = edge[k][0], v[k] = edge[k][1];
  std::vector<glm::quat> out(n);
  engine().rotationBetween(u, v, out);
  Max map, angle, norm;
  for (std::size_t i = 0; i < n; ++i) {
    const oracle::Q q = oracle::of(out[i]);
    const auto uu = oracle::unit3(u[i].x, u[i].y, u[i].z);
    const auto vv = oracle::unit3(v[i].x, v[i].y, v[i].z);
    const auto r = oracle::rotate(q, uu);
    map.add(std::sqrt((r[0] - vv[0]) * (r[0] - vv[0]) + (r[1] - vv[1]) * (r[1] - vv[1]) + (r[2] - vv[2]) * (r[2] - vv[2])), i);
    const L c = uu[0] * vv[0] + uu[1] * vv[1] + uu[2] * vv[2];
    const L sx = uu[1] * vv[2] - uu[2] * vv[1], sy = uu[2] * vv[0] - uu[0] * vv[2], sz = uu[0] * vv[1] - uu[1] * vv[0];
    angle.add(std::abs(oracle::angleOf(q) - std::atan2(std::sqrt(sx * sx + sy * sy + sz * sz), c)), i);
    norm.add(std::abs(std::sqrt(oracle::dot(q, q)) - 1), i);
  }
  report(label("rotationBetween, |R u - v| (unit u, v)"), map, 1e-6);
  report(label("rotationBetween, angle - angle(u, v)"), angle, 1e-6);
  report(label("rotationBetween, | |q| - 1 |"), norm, 2 * kEps);
}

TEST_P(Convert, BadArgumentsAreRejected) {
  std::vector<float> in(8), out(9);
  EXPECT_THROW(engine().convert({RotationFormat::Matrix}, in, {RotationFormat::QuatXyzw}, out), Error);
  EXPECT_THROW(engine().convert({RotationFormat::QuatXyzw}, in, {RotationFormat::Matrix}, out), Error);
  std::vector<float> e(6);
  std::vector<std::uint32_t> flags(3);
  EXPECT_THROW(engine().convert({RotationFormat::QuatXyzw}, in, {RotationFormat::Euler}, e, flags), Error);
  std::vector<float> rv(6);
  std::vector<std::uint32_t> two(2);
  EXPECT_THROW(engine().convert({RotationFormat::QuatXyzw}, in, {RotationFormat::RotVec}, rv, two), Error);
  // partial overlap
  std::vector<float> buf(32);
  EXPECT_THROW(engine().convert({RotationFormat::QuatXyzw}, std::span<const float>(buf.data(), 8),
                                {RotationFormat::QuatXyzw}, std::span<float>(buf.data() + 4, 8)),
               Error);
  Future f = engine().convertAsync({RotationFormat::Matrix}, in, {RotationFormat::QuatXyzw}, out);
  EXPECT_THROW(f.wait(), Error);
  std::vector<glm::quat> qa(3), qb(2);
  std::vector<float> ang(3);
  EXPECT_THROW(engine().angleBetween(qa, qb, ang), Error);
}

TEST_P(Convert, AsyncMatchesSync) {
  const auto q = quaternions(70000, 20);
  const std::size_t n = q.size() / 4;
  ref::EulerSequence seq;
  ASSERT_TRUE(ref::parseEulerSequence("zxz", false, seq));
  std::vector<float> e1(3 * n), e2(3 * n);
  std::vector<std::uint32_t> f1(n), f2(n);
  engine().convert({RotationFormat::QuatXyzw}, q, {RotationFormat::Euler, seq, true}, e1, f1);
  engine().convertAsync({RotationFormat::QuatXyzw}, q, {RotationFormat::Euler, seq, true}, e2, f2).wait();
  EXPECT_EQ(e1, e2);
  EXPECT_EQ(f1, f2);
  const std::span<const glm::quat> in(reinterpret_cast<const glm::quat*>(q.data()), n);
  std::vector<glm::quat> c1(n), c2(n);
  engine().inverse(in, c1);
  engine().inverseAsync(in, c2).wait();
  EXPECT_EQ(0, std::memcmp(c1.data(), c2.data(), n * sizeof(glm::quat)));
}

// Small calls (batched through the multi-call kernels on Vulkan) give the bits of one big call.
TEST_P(Convert, SmallCallsMatchOneCall) {
  const auto q = quaternions(300, 21);
  std::vector<float> big(9 * 300), small(9 * 300);
  engine().convert({RotationFormat::QuatXyzw}, q, {RotationFormat::Matrix}, big);
  for (std::size_t i = 0; i < 300; i += 7) {
    const std::size_t k = std::min<std::size_t>(7, 300 - i);
    engine().convert({RotationFormat::QuatXyzw}, std::span<const float>(q.data() + 4 * i, 4 * k),
                     {RotationFormat::Matrix}, std::span<float>(small.data() + 9 * i, 9 * k));
  }
  EXPECT_EQ(big, small);
}

TEST(ConvertLayout, ParsesTheCliNames) {
  for (const char* name : {"quat-wxyz", "quat-xyzw", "matrix", "rotvec", "axis-angle-deg", "axis-angle-rad",
                           "euler-deg:i:zyx", "euler-rad:e:xyz", "euler-deg:i:zxz"}) {
    RotationLayout l;
    std::string error;
    ASSERT_TRUE(parseRotationLayout(name, l, error)) << name << ": " << error;
    EXPECT_EQ(toString(l), name);
  }
  RotationLayout l;
  std::string error;
  EXPECT_TRUE(parseRotationLayout("euler-deg:zyx", l, error));
  EXPECT_TRUE(l.sequence.intrinsic && l.degrees);
  EXPECT_FALSE(parseRotationLayout("euler-deg:zzx", l, error));
  EXPECT_FALSE(parseRotationLayout("quat", l, error));
  EXPECT_NE(error.find("not a rotation format"), std::string::npos);
}

}  // namespace
}  // namespace vkrot::test
