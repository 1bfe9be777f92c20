// The quaternion kernels (slerp element-wise and along one arc, compose) on every backend
// (Vulkan, CpuFast, Cpu) against the float CPU reference (Backend::Cpu) and the long-double
// oracle, in place and out of place, with odd sizes, edge cases and non-finite elements. Bounds
// (tests/support/checks.hpp): slerp angle error <= 4e-7 rad (times the conditioning of a direct
// path beyond pi/2), | |q| - 1 | <= 4 eps; compose <= 4 eps |a||b| per component, and on the CPU
// backends the reference's very bits.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "support/checks.hpp"
#include "support/double_reference.hpp"
#include "support/engines.hpp"
#include "support/gpu_environment.hpp"
#include "support/kernel_cases.hpp"
#include "support/random_data.hpp"
#include "vkrot/engine.hpp"

namespace vkrot::test {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr double kPi = std::numbers::pi;
const std::vector<std::size_t> kSizes{0, 1, 3, 7, 15, 17, 63, 64, 65, 255, 257, 2051, 65537};

class QuatKernels : public BackendTest {
 protected:
  // Random batch size: 2^20, but 2^16 on the Cpu backend, which is the reference itself (its
  // accuracy against the oracle over millions of cases is reference_test's).
  std::size_t batch() const { return GetParam() == Backend::Cpu ? kBatch / 16 : kBatch; }
  std::string label(const std::string& what) const {
    return std::string(toString(GetParam())) + " " + what;
  }
};

INSTANTIATE_TEST_SUITE_P(Backends, QuatKernels,
                         ::testing::Values(Backend::Vulkan, Backend::CpuFast, Backend::Cpu),
                         backendName);

// ---------------------------------------------------------------- slerp, element-wise

void checkSlerpEach(Engine& dev, const std::string& label, const SlerpBatch& b, SlerpPath path,
                    bool report) {
  const std::size_t n = b.t.size();
  std::vector<glm::quat> out(n), ref(n), inPlace0 = b.q0, inPlace1 = b.q1;
  dev.slerp(b.q0, b.q1, b.t, out, path);
  cpuEngine().slerp(b.q0, b.q1, b.t, ref, path);
  dev.slerp(inPlace0, b.q1, b.t, inPlace0, path);
  dev.slerp(b.q0, inPlace1, b.t, inPlace1, path);
  EXPECT_EQ(countDifferent(inPlace0, out), 0u) << label << ": in place (out = q0) differs";
  EXPECT_EQ(countDifferent(inPlace1, out), 0u) << label << ": in place (out = q1) differs";
  SlerpAccuracy acc{label};
  for (std::size_t i = 0; i < n; ++i) {
    acc.add(i, out[i], ref[i], slerpExact(b.q0[i], b.q1[i], b.t[i], path == SlerpPath::Shortest),
            b.t[i], path == SlerpPath::Shortest ? 1.0 : directConditioning(b.q0[i], b.q1[i]));
  }
  if (report) {
    acc.report();
  } else {
    EXPECT_EQ(acc.failures, 0u) << label;
  }
}

TEST_P(QuatKernels, SlerpEachRandomShortest) {
  checkSlerpEach(engine(), label("slerp_each shortest, angles 1e-7..pi, t in [-0.5, 1.5]"),
                 randomSlerps(batch(), 1600, SlerpPath::Shortest), SlerpPath::Shortest, true);
}

TEST_P(QuatKernels, SlerpEachRandomInterpolating) {
  // t in [0, 1]: here the rotation angle itself is held to 4e-7 rad too.
  RandomData rnd(1601);
  SlerpBatch b;
  for (std::size_t i = 0; i < batch(); ++i) {
    auto [a, c] = rnd.slerpPair(1e-7, kPi);
    b.add(a, c, float(rnd.uniform(0, 1)));
  }
  checkSlerpEach(engine(), label("slerp_each shortest, t in [0, 1]"), b, SlerpPath::Shortest, true);
}

TEST_P(QuatKernels, SlerpEachRandomDirect) {
  checkSlerpEach(engine(), label("slerp_each direct, quaternion angles up to 3pi/4"),
                 randomSlerps(batch(), 1602, SlerpPath::Direct), SlerpPath::Direct, true);
}

TEST_P(QuatKernels, SlerpEachSizes) {
  for (std::size_t n : kSizes) {
    checkSlerpEach(engine(), label("slerp_each N=" + std::to_string(n)),
                   randomSlerps(n, 1603 + n, SlerpPath::Shortest), SlerpPath::Shortest, false);
  }
}

TEST_P(QuatKernels, SlerpEachEdgeCases) {
  RandomData rnd(1604);
  SlerpBatch b;
  const float ts[] = {0.0f, 1.0f, -0.5f, 1.5f, 0.5f, 1e-7f, 1.0f - 6e-8f};
  for (int k = 0; k < 200; ++k) {
    const glm::quat a = rnd.unitQuat();
    const glm::quat neg = q(-a.w, -a.x, -a.y, -a.z);
    auto [n0, n1] = rnd.slerpPair(kPi - 1e-3, kPi - 1e-7);  // near 180° apart as rotations
    auto [s0, s1] = rnd.slerpPair(1e-7, 2e-7);               // tiny angles
    const glm::quat small = q(a.w * 1e-3f, a.x * 1e-3f, a.y * 1e-3f, a.z * 1e-3f);
    const glm::quat big = q(a.w * 1e3f, a.x * 1e3f, a.y * 1e3f, a.z * 1e3f);
    const glm::quat huge = q(a.w * 1e25f, a.x * 1e25f, a.y * 1e25f, a.z * 1e25f);  // rescaled norms
    const glm::quat tiny = q(a.w * 1e-25f, a.x * 1e-25f, a.y * 1e-25f, a.z * 1e-25f);
    auto [r0, r1] = rnd.slerpPair(0.1, 3.0);
    for (float t : ts) {
      b.add(a, a, t);      // identical
      b.add(a, neg, t);    // antipodal: the same rotation
      b.add(n0, n1, t);    // near-antipodal rotations (dot ~ 0)
      b.add(s0, s1, t);
      b.add(small, r1, t);  // non-unit inputs
      b.add(r0, big, t);
      b.add(huge, r1, t);
      b.add(r0, tiny, t);
    }
  }
  checkSlerpEach(engine(), label("slerp_each edge cases"), b, SlerpPath::Shortest, true);
}

TEST_P(QuatKernels, SlerpEachEndpointsAreExact) {
  // t = 0 gives q0 and t = 1 gives q1 (flipped for the shortest path), within the bounds.
  RandomData rnd(504);
  SlerpBatch b;
  for (int k = 0; k < 1000; ++k) {
    auto [a, c] = rnd.slerpPair(1e-3, 3.0);
    b.add(a, c, 0.0f);
    b.add(a, c, 1.0f);
  }
  std::vector<glm::quat> out(b.t.size());
  engine().slerp(b.q0, b.q1, b.t, out);
  for (std::size_t i = 0; i < out.size(); ++i) {
    const glm::quat& want = b.t[i] == 0 ? b.q0[i] : b.q1[i];
    EXPECT_LE(rotationAngleBetween(toDouble(out[i]), toDouble(want)), kSlerpAngleBound) << i;
  }
}

TEST_P(QuatKernels, SlerpEachNonFiniteElements) {
  RandomData rnd(1605);
  SlerpBatch b;
  for (int k = 0; k < 40; ++k) {
    auto [a, c] = rnd.slerpPair(1e-3, 3.0);
    b.add(a, c, float(rnd.uniform(0, 1)));
  }
  // In whole vectors and in the partial one at the end (40 = 2 x 16 + 8).
  const std::vector<std::size_t> bad{5, 6, 7, 8, 9, 33, 34, 35, 36, 37, 38};
  b.t[5] = kNaN;
  b.t[6] = kInf;
  b.q0[7].x = kNaN;
  b.q1[8].w = -kInf;
  b.q0[9] = q(0, 0, 0, 0);
  b.q1[33] = q(0, 0, 0, 0);
  b.t[34] = -kInf;
  b.q0[35].z = kInf;
  b.q1[36].y = kNaN;
  b.q0[37] = q(kInf, kInf, kInf, kInf);
  b.q0[38] = b.q1[38];  // identical endpoints (Omega = 0) with an infinite t
  b.t[38] = kInf;
  std::vector<glm::quat> out(b.t.size()), ref(b.t.size());
  for (SlerpPath path : {SlerpPath::Shortest, SlerpPath::Direct}) {
    engine().slerp(b.q0, b.q1, b.t, out, path);
    cpuEngine().slerp(b.q0, b.q1, b.t, ref, path);
    for (std::size_t i = 0; i < out.size(); ++i) {
      const bool wantFinite = std::find(bad.begin(), bad.end(), i) == bad.end();
      for (const glm::quat& r : {out[i], ref[i]}) {
        const bool finite = std::isfinite(r.x) && std::isfinite(r.y) && std::isfinite(r.z) && std::isfinite(r.w);
        EXPECT_EQ(finite, wantFinite) << "element " << i;
      }
    }
  }
}

// ---------------------------------------------------------------- slerp along one arc

// vsReference > 0: far extrapolation, compared with the reference only (the float arc's own
// error, t times that of Omega, is the same for both).
void checkSlerpArc(Engine& dev, const std::string& label, const glm::quat& a, const glm::quat& b,
                   const std::vector<float>& t, SlerpPath path, bool report, double vsReference = 0) {
  std::vector<glm::quat> out(t.size()), ref(t.size());
  dev.slerp(a, b, t, out, path);
  cpuEngine().slerp(a, b, t, ref, path);
  if (vsReference > 0) {
    double worst = 0;
    for (std::size_t i = 0; i < t.size(); ++i)
      worst = std::max(worst, rotationAngleBetween(toDouble(out[i]), toDouble(ref[i])) / 2);
    std::printf("[ measured ] %s: vs reference max %.3g rad\n", label.c_str(), worst);
    EXPECT_LE(worst, vsReference) << label;
    return;
  }
  SlerpAccuracy acc{label};
  for (std::size_t i = 0; i < t.size(); ++i) {
    acc.add(i, out[i], ref[i], slerpExact(a, b, t[i], path == SlerpPath::Shortest), t[i],
            path == SlerpPath::Shortest ? 1.0 : directConditioning(a, b));
  }
  if (report) {
    acc.report();
  } else {
    EXPECT_EQ(acc.failures, 0u) << label;
  }
}

TEST_P(QuatKernels, SlerpArcRandom) {
  RandomData rnd(1700);
  std::vector<float> t(batch());
  for (auto& u : t) u = float(rnd.uniform(-0.5, 1.5));
  for (double angle : {1e-7, 1e-4, 0.5, 2.0, kPi - 1e-6}) {
    auto [a, b] = rnd.slerpPair(angle, angle);
    checkSlerpArc(engine(), label("slerp_arc rotation angle " + std::to_string(angle)), a, b, t,
                  SlerpPath::Shortest, true);
  }
  auto [a, b] = rnd.slerpPair(4.0, 4.0);
  checkSlerpArc(engine(), label("slerp_arc direct, rotation angle 4"), a, b, t, SlerpPath::Direct, true);
}

TEST_P(QuatKernels, SlerpArcSizesAndEdges) {
  RandomData rnd(1701);
  for (std::size_t n : kSizes) {
    std::vector<float> t(n);
    for (auto& u : t) u = float(rnd.uniform(-0.5, 1.5));
    auto [a, b] = rnd.slerpPair(0.01, 3.0);
    checkSlerpArc(engine(), label("slerp_arc N=" + std::to_string(n)), a, b, t, SlerpPath::Shortest, false);
  }
  const std::vector<float> t{0.0f, 1.0f, -0.5f, 1.5f, 0.25f, 1e-7f, 0.999999f};
  const glm::quat a = rnd.unitQuat();
  checkSlerpArc(engine(), label("slerp_arc identical"), a, a, t, SlerpPath::Shortest, false);
  checkSlerpArc(engine(), label("slerp_arc antipodal"), a, q(-a.w, -a.x, -a.y, -a.z), t, SlerpPath::Shortest, false);
  checkSlerpArc(engine(), label("slerp_arc non-unit"), q(2, 0, 0, 0), q(0, 0, 0, 0.001f), t,
                SlerpPath::Shortest, false);
  auto [c0, c1] = rnd.slerpPair(4.0, 4.0);
  if (!onVulkan()) {
    // Far extrapolation: t Omega beyond 1e5 rad takes the fast path's scalar sin. (A device's
    // float sin is not held to this for such arguments.)
    checkSlerpArc(engine(), label("slerp_arc far extrapolation (scalar sin path)"), c0, c1,
                  {3e4f, -3e4f, 1e5f, 2.5e5f, -1e6f, 123456.7f}, SlerpPath::Direct, false, 1e-6);
  }
  // NaN and infinite t give non-finite results, only there.
  std::vector<float> bad(20, 0.5f);
  bad[3] = kNaN;
  bad[17] = kInf;
  std::vector<glm::quat> out(bad.size());
  engine().slerp(a, c1, bad, out);
  for (std::size_t i = 0; i < out.size(); ++i) EXPECT_EQ(std::isfinite(out[i].w), i != 3 && i != 17) << i;
}

// ---------------------------------------------------------------- compose

void checkCompose(Engine& dev, const std::string& label, const std::vector<glm::quat>& a,
                  const std::vector<glm::quat>& b, bool report) {
  const bool right = b.size() == 1 && a.size() != 1;
  std::vector<glm::quat> out(a.size()), ref(a.size());
  right ? dev.compose(a, b[0], out) : dev.compose(a, b, out);
  right ? cpuEngine().compose(a, b[0], ref) : cpuEngine().compose(a, b, ref);
  if (dev.backend() != Backend::Vulkan) {  // the device may contract to FMA
    EXPECT_EQ(countDifferent(out, ref), 0u) << label << ": not the reference's bits";
  }
  std::vector<glm::quat> inPlace = a;
  right ? dev.compose(inPlace, b[0], inPlace) : dev.compose(inPlace, b, inPlace);
  EXPECT_EQ(countDifferent(inPlace, out), 0u) << label << ": in place (out = a) differs";
  if (!right) {
    inPlace = b;
    dev.compose(a, inPlace, inPlace);
    EXPECT_EQ(countDifferent(inPlace, out), 0u) << label << ": in place (out = b) differs";
  }
  ErrorStats devStats, refStats;
  std::size_t failures = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const glm::quat& bi = right ? b[0] : b[i];
    const glm::dquat exact = composeExact(a[i], bi);
    const double scale = glm::length(toDouble(a[i])) * glm::length(toDouble(bi)) * kEps;
    auto err = [&](const glm::quat& r) {
      const glm::dquat d = toDouble(r);
      return std::max({std::abs(d.x - exact.x), std::abs(d.y - exact.y), std::abs(d.z - exact.z),
                       std::abs(d.w - exact.w)}) / scale;
    };
    const double ed = err(out[i]), er = err(ref[i]);
    devStats.add(ed, i);
    refStats.add(er, i);
    if (!(ed <= kComposeBoundEps && er <= kComposeBoundEps) && failures++ < 5)
      ADD_FAILURE() << label << " element " << i << ": " << ed << " eps|a||b|, reference " << er;
  }
  if (report) {
    std::printf("[ measured ] %s: %s; cpu %s\n", label.c_str(), devStats.summary("eps*|a||b|").c_str(),
                refStats.summary("eps*|a||b|").c_str());
  }
  EXPECT_EQ(failures, 0u) << label;
}

TEST_P(QuatKernels, ComposeRandom) {
  RandomData rnd(1800);
  const auto a = randomQuats(rnd, batch()), b = randomQuats(rnd, batch());
  checkCompose(engine(), label("compose_each"), a, b, true);
  checkCompose(engine(), label("compose_right"), a, {rnd.quat(0.5, 2)}, true);
}

TEST_P(QuatKernels, ComposeSizesAndNonFinite) {
  RandomData rnd(1801);
  for (std::size_t n : kSizes) {
    const auto a = randomQuats(rnd, n), b = randomQuats(rnd, n);
    checkCompose(engine(), label("compose_each N=" + std::to_string(n)), a, b, false);
    checkCompose(engine(), label("compose_right N=" + std::to_string(n)), a, {rnd.quat(0.5, 2)}, false);
  }
  auto a = randomQuats(rnd, 37), b = randomQuats(rnd, 37);
  a[3].y = kNaN;
  b[35].w = kInf;
  std::vector<glm::quat> out(a.size());
  engine().compose(a, b, out);
  for (std::size_t i = 0; i < out.size(); ++i) {
    const bool finite = std::isfinite(out[i].x) && std::isfinite(out[i].y) && std::isfinite(out[i].z) &&
                        std::isfinite(out[i].w);
    EXPECT_EQ(finite, i != 3 && i != 35) << i;
  }
}

TEST_P(QuatKernels, ComposeSemantics) {
  // a·b applies b first: rotating by the product equals rotating by b, then by a.
  RandomData rnd(703);
  std::vector<glm::quat> a(1000), b(1000), ab(1000);
  for (std::size_t i = 0; i < a.size(); ++i) {
    a[i] = rnd.unitQuat();
    b[i] = rnd.unitQuat();
  }
  engine().compose(a, b, ab);
  for (std::size_t i = 0; i < a.size(); ++i) {
    const glm::vec3 p = rnd.point(1, 10);
    const glm::dvec3 viaProduct = rotateExact(ab[i], p);
    const glm::dvec3 stepwise = rotateExact(a[i], glm::vec3(rotateExact(b[i], p)));
    EXPECT_LE(glm::length(viaProduct - stepwise), 1e-5 * glm::length(glm::dvec3(p))) << i;
  }
  // Identity on either side changes nothing, bit for bit.
  std::vector<glm::quat> out(a.size());
  engine().compose(a, q(1, 0, 0, 0), out);
  EXPECT_EQ(countDifferent(out, a), 0u);
}

}  // namespace
}  // namespace vkrot::test
