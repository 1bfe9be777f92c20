// The CPU fast path's SIMD conversion loops (src/cpufast/convert_simd.cpp): quaternion -> matrix,
// matrix -> quaternion, quaternion -> Euler angles (and gimbal-lock flags) and Euler angles ->
// quaternion are within convert_ops_test's bounds of the long-double oracle and near the scalar
// reference's results (Backend::Cpu), with the reference's gimbal-lock flags, for every element,
// in all 24 Euler conventions, in radians and degrees, in both quaternion orders; the edge cases
// at every position of a SIMD vector. Their bits do not depend on partial vectors, the output's
// alignment (non-temporal stores), the thread count or the SIMD target. The oracle bounds over
// 1 M cases are convert_ops_test's.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <hwy/targets.h>

#include "cpufast/cpufast.hpp"
#include "support/convert_oracle.hpp"
#include "support/engines.hpp"
#include "vkrot/convert.hpp"
#include "vkrot/engine.hpp"

namespace vkrot::test {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Elements whose bits differ (NaN equals NaN); `per` floats an element.
std::size_t differing(const std::vector<float>& a, const std::vector<float>& b, std::size_t per) {
  EXPECT_EQ(a.size(), b.size());
  std::size_t diff = 0;
  for (std::size_t i = 0; i < a.size() / per; ++i) {
    bool same = true;
    for (std::size_t k = 0; k < per; ++k) {
      const float x = a[per * i + k], y = b[per * i + k];
      same = same && (std::memcmp(&x, &y, sizeof x) == 0 || (std::isnan(x) && std::isnan(y)));
    }
    if (!same && diff < 3) std::printf("  element %zu differs\n", i);
    diff += !same;
  }
  return diff;
}

// Edge-case quaternions (identity, half turns about axes and diagonals, angles near 0 and pi,
// gimbal lock of zyx and xyz, non-unit, zero), each also at every position of a vector: the list
// is repeated after 0 .. 16 random fillers. Then random ones up to n.
std::vector<float> quaternions(std::size_t n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g;
  const auto unitInto = [](std::vector<float>& v, double x, double y, double z, double w) {
    const double s = std::sqrt(x * x + y * y + z * z + w * w);
    v.insert(v.end(), {float(x / s), float(y / s), float(z / s), float(w / s)});
  };
  std::vector<float> edges;
  const auto push = [&](double x, double y, double z, double w) { unitInto(edges, x, y, z, w); };
  push(0, 0, 0, 1), push(1, 0, 0, 0), push(0, 1, 0, 0), push(0, 0, 1, 0), push(1, 1, 0, 0), push(0, 1, 1, 0);
  push(1, 1, 1, 0), push(0, 0, 0, -1), push(-1, 0, 0, 0), push(1, 0, 1, 0), push(1, 0, -1, 0);
  for (double a : {1e-30, 1e-10, 1e-7, 1e-4}) {
    push(a, 0, 0, 1), push(a, -a, 2 * a, 1), push(1, a, 0, 0), push(1, 0.3, 0.2, a), push(0.3, 1, 0.2, -a);
  }
  // pitch +-90 degrees (zyx) and the like: w = +-y, x = +-z
  push(0.5, 0.5, 0.5, 0.5), push(0.5, -0.5, 0.5, -0.5), push(0.3, 0.7, 0.3, 0.7), push(-0.2, 0.4, 0.2, 0.4);
  edges.insert(edges.end(), {3e-3f, -2e-3f, 1e-3f, 5e-3f});
  edges.insert(edges.end(), {300.0f, 200.0f, -100.0f, 50.0f});
  edges.insert(edges.end(), {0.0f, 0.0f, 0.0f, 0.0f});
  std::vector<float> q;
  for (int shift = 0; shift <= 16; ++shift) {
    for (int f = 0; f < shift; ++f) unitInto(q, g(rng), g(rng), g(rng), g(rng));
    q.insert(q.end(), edges.begin(), edges.end());
  }
  while (q.size() < 4 * n) unitInto(q, g(rng), g(rng), g(rng), g(rng));
  q.resize(4 * n);
  return q;
}

// Matrices of those quaternions (every trace); every 4th scaled, every 4th + 1 perturbed by up
// to 1e-2 per entry, every 4th + 2 by up to 1e-5 (the projection's work).
std::vector<float> matrices(const std::vector<float>& q) {
  const std::size_t n = q.size() / 4;
  std::vector<float> m(9 * n);
  cpuEngine().convert({RotationFormat::QuatXyzw}, q, {RotationFormat::Matrix}, m);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<float> noise(-1.0f, 1.0f);
  for (std::size_t i = 0; i < n; ++i) {
    for (int k = 0; k < 9; ++k) {
      float& e = m[9 * i + k];
      if (i % 4 == 0) e *= std::pow(10.0f, float(int(i % 7) - 3));
      if (i % 4 == 1) e += 1e-2f * noise(rng);
      if (i % 4 == 2) e += 1e-5f * noise(rng);
    }
  }
  return m;
}

const char* const kSequences[] = {"xyz", "xzy", "yxz", "yzx", "zxy", "zyx",
                                  "xyx", "xzx", "yxy", "yzy", "zxz", "zyz"};

// Every layout pair the SIMD loops cover, with inputs: calls f(from, in, to).
template <class F>
void forEachPair(std::size_t n, const F& f) {
  const auto q = quaternions(n, 31);
  std::vector<float> w(q.size());
  for (std::size_t i = 0; i < q.size(); i += 4) w[i] = q[i + 3], w[i + 1] = q[i], w[i + 2] = q[i + 1], w[i + 3] = q[i + 2];
  const auto m = matrices(q);
  for (RotationFormat qf : {RotationFormat::QuatXyzw, RotationFormat::QuatWxyz}) {
    const auto& in = qf == RotationFormat::QuatXyzw ? q : w;
    f(RotationLayout{qf}, in, RotationLayout{RotationFormat::Matrix});
    f(RotationLayout{RotationFormat::Matrix}, m, RotationLayout{qf});
  }
  std::mt19937_64 rng(41);
  std::uniform_real_distribution<float> ang(-4.0f, 4.0f);
  for (int s = 0; s < 24; ++s) {
    ref::EulerSequence seq;
    ASSERT_TRUE(ref::parseEulerSequence(kSequences[s % 12], s < 12, seq));
    const bool deg = s % 3 == 0;
    f(RotationLayout{s % 2 ? RotationFormat::QuatWxyz : RotationFormat::QuatXyzw}, s % 2 ? w : q,
      RotationLayout{RotationFormat::Euler, seq, deg});
    std::vector<float> e(3 * n);
    for (float& a : e) a = ang(rng) * (deg ? 57.29578f : 1.0f);
    for (std::size_t i = 0; i < 48 && i < e.size(); ++i) e[i] = float(i % 4) * float(kPi / 2) - 3.0f;
    f(RotationLayout{RotationFormat::Euler, seq, deg}, e, RotationLayout{s % 2 ? RotationFormat::QuatXyzw : RotationFormat::QuatWxyz});
  }
}

// Runs one conversion (and the flags for Euler out).
struct Result {
  std::vector<float> out;
  std::vector<float> flags;  // the uint32 flags as their bits
};
Result run(Engine& e, const RotationLayout& from, std::span<const float> in, const RotationLayout& to,
           std::size_t outOffset = 0) {
  const std::size_t n = in.size() / floatsPerRotation(from.format);
  std::vector<float> buf(outOffset + n * floatsPerRotation(to.format));
  std::vector<std::uint32_t> flags(to.format == RotationFormat::Euler ? n : 0);
  e.convert(from, in, to, std::span<float>(buf).subspan(outOffset), flags);
  Result r;
  r.out.assign(buf.begin() + std::ptrdiff_t(outOffset), buf.end());
  r.flags.resize(flags.size());
  if (!flags.empty()) std::memcpy(r.flags.data(), flags.data(), flags.size() * sizeof(float));
  return r;
}

bool anyNan(const float* p, std::size_t k) {
  for (std::size_t c = 0; c < k; ++c)
    if (std::isnan(p[c])) return true;
  return false;
}

// The input quaternion of element i (xyzw or wxyz floats) for the oracle.
oracle::Q quatIn(const RotationLayout& layout, const float* p) {
  return layout.format == RotationFormat::QuatWxyz ? oracle::Q{p[1], p[2], p[3], p[0]} : oracle::of(p);
}

// The fast path's conversions take the reference's methods with fewer operations (one
// normalisation, reciprocals, an atan2 with one division), so their bits are not the reference's:
// every element is checked against the long-double oracle with convert_ops_test's bounds
// (vkrot/convert.hpp), its distance from the reference's result is bounded, a NaN from the
// reference (the zero quaternion) is a NaN here, and the gimbal-lock flags are the reference's.
// EveryTargetGivesTheSameBits carries these results to every SIMD target.
TEST(ConvertFast, WithinTheBoundsOfTheOracleAndNearTheReference) {
  constexpr double kEps = std::numeric_limits<float>::epsilon();
  struct Worst {
    double oracle = 0, ref = 0;
  };
  Worst qm, mq, qe, eq;
  double normDev = 0;
  std::size_t pairs = 0, flagDiffs = 0;
  forEachPair(70001, [&](const RotationLayout& from, const std::vector<float>& in, const RotationLayout& to) {
    const Result want = run(cpuEngine(), from, in, to);
    const Result got = run(cpuFastEngine(), from, in, to);
    const std::string what = toString(from) + " -> " + toString(to);
    const std::size_t fi = floatsPerRotation(from.format), fo = floatsPerRotation(to.format);
    const std::size_t n = in.size() / fi;
    const bool wxyzOut = to.format == RotationFormat::QuatWxyz;
    const auto quatOut = [&](const float* p) { return wxyzOut ? oracle::Q{p[1], p[2], p[3], p[0]} : oracle::of(p); };
    const auto unitDev = [&](const oracle::Q& g) {
      normDev = std::max(normDev, double(std::abs(std::sqrt(oracle::dot(g, g)) - 1)));
    };
    ++pairs;
    for (std::size_t i = 0; i < n; ++i) {
      const float* x = &in[fi * i];
      const float* g = &got.out[fo * i];
      const float* w = &want.out[fo * i];
      if (anyNan(w, fo)) {
        ASSERT_TRUE(anyNan(g, fo)) << what << " element " << i << ": the reference gives NaN";
        continue;
      }
      if (to.format == RotationFormat::Matrix) {
        const oracle::Q q = quatIn(from, x);
        const oracle::M o = oracle::matrix(q);
        const bool unit = std::abs(oracle::dot(q, q) - 1) < 1e-6;
        double e = 0, r = 0;
        for (int k = 0; k < 9; ++k) {
          e = std::max(e, double(std::abs(g[k] - o[k])));
          r = std::max(r, double(std::abs(g[k] - w[k])));
        }
        ASSERT_LE(e, (unit ? 5 : 6) * kEps) << what << " element " << i;
        qm.oracle = std::max(qm.oracle, e), qm.ref = std::max(qm.ref, r);
      } else if (from.format == RotationFormat::Matrix) {
        const oracle::Q q = quatOut(g);
        const double e = double(oracle::rotationError(q, oracle::quatOfMatrix(x)));
        const double r = double(oracle::rotationError(q, quatOut(w)));
        ASSERT_LE(e, 1.2e-6) << what << " element " << i;
        ASSERT_GE(q.w, 0) << what << " element " << i;
        unitDev(q);
        mq.oracle = std::max(mq.oracle, e), mq.ref = std::max(mq.ref, r);
      } else if (to.format == RotationFormat::Euler) {
        const double f = to.degrees ? kPi / 180.0 : 1.0;
        const oracle::Q q = quatIn(from, x);
        const oracle::Q back = oracle::fromEuler(to.sequence, g[0] * f, g[1] * f, g[2] * f);
        const double e = double(oracle::rotationError(back, q));
        const double r = double(oracle::rotationError(back, oracle::fromEuler(to.sequence, w[0] * f, w[1] * f, w[2] * f)));
        ASSERT_LE(e, 1.5e-6) << what << " element " << i;
        const bool proper = to.sequence.axes[0] == to.sequence.axes[2];
        const double lo = proper ? 0.0 : -kPi / 2, hi = proper ? kPi : kPi / 2, tol = 1e-6;
        ASSERT_TRUE(g[1] * f >= lo - tol && g[1] * f <= hi + tol && std::abs(g[0] * f) <= kPi + tol &&
                    std::abs(g[2] * f) <= kPi + tol)
            << what << " element " << i << ": angles out of range";
        if (std::memcmp(&got.flags[i], &want.flags[i], sizeof(float)) != 0) {
          if (flagDiffs < 3) std::printf("  %s element %zu: gimbal flag differs\n", what.c_str(), i);
          ++flagDiffs;
        }
        std::uint32_t flag;
        std::memcpy(&flag, &got.flags[i], sizeof flag);
        if (flag) {
          ASSERT_EQ(g[2], 0.0f) << what << " element " << i << ": locked, third angle not 0";
        }
        qe.oracle = std::max(qe.oracle, e), qe.ref = std::max(qe.ref, r);
      } else {
        const double f = from.degrees ? kPi / 180.0 : 1.0;
        const oracle::Q q = quatOut(g);
        const double e = double(oracle::rotationError(q, oracle::fromEuler(from.sequence, x[0] * f, x[1] * f, x[2] * f)));
        const double r = double(oracle::rotationError(q, quatOut(w)));
        ASSERT_LE(e, 6e-7) << what << " element " << i;
        unitDev(q);
        eq.oracle = std::max(eq.oracle, e), eq.ref = std::max(eq.ref, r);
      }
    }
  });
  EXPECT_EQ(pairs, 4u + 48u);
  std::printf("[ measured ] CpuFast quat -> matrix: per entry vs oracle %.3g, vs reference %.3g\n", qm.oracle, qm.ref);
  std::printf("[ measured ] CpuFast matrix -> quat: rotation vs oracle %.3g rad, vs reference %.3g rad\n", mq.oracle, mq.ref);
  std::printf("[ measured ] CpuFast quat -> Euler: rotation vs oracle %.3g rad, vs reference %.3g rad\n", qe.oracle, qe.ref);
  std::printf("[ measured ] CpuFast Euler -> quat: rotation vs oracle %.3g rad, vs reference %.3g rad\n", eq.oracle, eq.ref);
  std::printf("[ measured ] CpuFast quaternion outputs: | |q| - 1 | max %.3g\n", normDev);
  // distance from the reference: at most the two bounds from the oracle together, and in
  // practice well inside (both round the same formulas)
  EXPECT_LE(qm.ref, 5 * kEps);
  EXPECT_LE(mq.ref, 1.2e-6);
  EXPECT_LE(qe.ref, 1.5e-6);
  EXPECT_LE(eq.ref, 5e-7);
  EXPECT_LE(normDev, 3e-7);
  EXPECT_EQ(flagDiffs, 0u) << "gimbal-lock flags that are not the reference's";
}

// Partial vectors: each element alone, and runs of 1 .. 40 at every offset, give the bits of one
// whole call.
TEST(ConvertFast, PartialVectorsGiveTheBitsOfOneCall) {
  forEachPair(300, [&](const RotationLayout& from, const std::vector<float>& in, const RotationLayout& to) {
    const std::size_t fi = floatsPerRotation(from.format), fo = floatsPerRotation(to.format);
    const Result whole = run(cpuFastEngine(), from, in, to);
    std::vector<float> parts(whole.out.size()), flags(whole.flags.size());
    for (std::size_t i = 0, len = 1; i < in.size() / fi; i += len, len = len % 40 + 1) {
      const std::size_t k = std::min(len, in.size() / fi - i);
      const Result r = run(cpuFastEngine(), from, std::span<const float>(in).subspan(fi * i, fi * k), to);
      std::copy(r.out.begin(), r.out.end(), parts.begin() + std::ptrdiff_t(fo * i));
      std::copy(r.flags.begin(), r.flags.end(), flags.begin() + std::ptrdiff_t(i));
    }
    EXPECT_EQ(differing(parts, whole.out, fo), 0u) << toString(from) << " -> " << toString(to);
    EXPECT_EQ(differing(flags, whole.flags, 1), 0u) << toString(from) << " -> " << toString(to);
  });
}

// Outputs of >= 16 MiB of quaternion <-> matrix go out through non-temporal stores after a peel
// to the first 64-byte boundary: the same bits at every alignment of the output and on 1 and 3
// threads as one call on the default pool, for all four conversions.
TEST(ConvertFast, LargeOutputsAtEveryAlignmentAndThreadCount) {
  const std::size_t n = (std::size_t(1) << 20) + 37;  // 16 MiB of quaternions, 36 of matrices
  const auto q = quaternions(n, 51);
  const auto m = matrices(std::vector<float>(q.begin(), q.begin() + std::ptrdiff_t(4 * n)));
  std::vector<float> e(3 * n);
  std::mt19937_64 rng(61);
  std::uniform_real_distribution<float> ang(-3.5f, 3.5f);
  for (float& a : e) a = ang(rng);
  static Engine one = makeEngine(Backend::CpuFast, 1);
  static Engine three = makeEngine(Backend::CpuFast, 3);
  ref::EulerSequence zyx;
  const struct {
    RotationLayout from;
    const std::vector<float>* in;
    RotationLayout to;
  } cases[] = {{{RotationFormat::QuatXyzw}, &q, {RotationFormat::Matrix}},
               {{RotationFormat::Matrix}, &m, {RotationFormat::QuatXyzw}},
               {{RotationFormat::QuatXyzw}, &q, {RotationFormat::Euler, zyx, false}},
               {{RotationFormat::Euler, zyx, false}, &e, {RotationFormat::QuatXyzw}}};
  for (const auto& c : cases) {
    const std::string what = toString(c.from) + " -> " + toString(c.to);
    const std::size_t fo = floatsPerRotation(c.to.format);
    const Result base = run(cpuFastEngine(), c.from, *c.in, c.to);
    for (std::size_t offset : {1, 2, 3, 5}) {
      EXPECT_EQ(differing(run(cpuFastEngine(), c.from, *c.in, c.to, offset).out, base.out, fo), 0u)
          << what << ", output offset " << offset << " floats";
    }
    EXPECT_EQ(differing(run(one, c.from, *c.in, c.to, 1).out, base.out, fo), 0u) << what << ", 1 thread";
    const Result r3 = run(three, c.from, *c.in, c.to, 3);
    EXPECT_EQ(differing(r3.out, base.out, fo), 0u) << what << ", 3 threads";
    EXPECT_EQ(differing(r3.flags, base.flags, 1), 0u) << what << ", 3 threads (flags)";
  }
}

// Restores the real CPU's targets when the test ends.
struct ForcedTargets {
  ~ForcedTargets() { hwy::SetSupportedTargetsForTest(0); }
};

TEST(ConvertFast, EveryTargetGivesTheSameBits) {
  ForcedTargets restore;
  std::vector<std::vector<float>> first;
  for (auto t : hwy::SupportedAndGeneratedTargets()) {
    hwy::SetSupportedTargetsForTest(t);
    ASSERT_STREQ(cpufast::targetName(), hwy::TargetName(t));
    std::size_t c = 0, diff = 0;
    forEachPair(70001, [&](const RotationLayout& from, const std::vector<float>& in, const RotationLayout& to) {
      const Result r = run(cpuFastEngine(), from, in, to);
      if (c == first.size()) {
        first.push_back(r.out);
        first.push_back(r.flags);
      } else {
        diff += differing(r.out, first[c], floatsPerRotation(to.format)) + differing(r.flags, first[c + 1], 1);
      }
      c += 2;
    });
    std::printf("[ target   ] %s: %zu elements differ from the first target\n", hwy::TargetName(t), diff);
    EXPECT_EQ(diff, 0u) << hwy::TargetName(t);
  }
}

}  // namespace
}  // namespace vkrot::test
