// The CPU fast path on every SIMD target this CPU can run (Highway's AVX3, AVX2, SSE4, SSSE3 and
// the x86-64 baseline, SCALAR or EMU128), forced one at a time with
// hwy::SetSupportedTargetsForTest: each test asserts first that every dispatch table of the
// library really calls the forced target, then checks every kernel against the float reference
// (Backend::Cpu) and the long-double oracle with the bounds of tests/support/checks.hpp and of
// vkrot/engine.hpp, the reference's very bits where src/cpufast/cpufast.hpp promises them, and
// the same bits for 1, 2 and 3 threads. (kernels_test runs the same bounds over 2^20-element
// batches on the best target only; cpufast_test compares the targets with one another.)
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <span>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <hwy/targets.h>

#include "cpufast/cpufast.hpp"
#include "support/checks.hpp"
#include "support/double_reference.hpp"
#include "support/engines.hpp"
#include "support/kernel_cases.hpp"
#include "support/random_data.hpp"
#include "support/simd_targets.hpp"
#include "support/trajectory_oracle.hpp"
#include "vkrot/engine.hpp"
#include "vkrot/pose.hpp"

namespace vkrot::test {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr double kPi = std::numbers::pi;
// Elements per accuracy batch: whole vectors of every width and a partial one.
constexpr std::size_t kCheckN = 4099;
// Elements per thread-count batch: above the parallel threshold (64 K), split into several
// chunks, odd so that the split leaves partial vectors.
constexpr std::size_t kThreadsN = 150007;

class Isa : public ::testing::TestWithParam<std::int64_t> {
 protected:
  void SetUp() override {
    hwy::SetSupportedTargetsForTest(GetParam());
    const auto used = cpufast::dispatchedTargets();
    ASSERT_STREQ(cpufast::targetName(), hwy::TargetName(GetParam()));
    ASSERT_EQ(used.point, GetParam()) << "point kernels: " << hwy::TargetName(used.point);
    ASSERT_EQ(used.quat, GetParam()) << "quaternion kernels: " << hwy::TargetName(used.quat);
    ASSERT_EQ(used.stream, GetParam()) << "stream: " << hwy::TargetName(used.stream);
  }
  void TearDown() override { hwy::SetSupportedTargetsForTest(0); }
  std::string label() const { return hwy::TargetName(GetParam()); }
};

INSTANTIATE_TEST_SUITE_P(Targets, Isa, ::testing::ValuesIn(runnableTargets()), targetTestName);

// ---------------------------------------------------------------- what is compiled and run

TEST(IsaBuild, EveryX86LevelIsCompiledAndTheBaselineRuns) {
  const std::int64_t compiled = cpufast::compiledTargets();
  std::printf("[ targets  ] compiled:");
  for (std::int64_t t = compiled; t != 0; t &= t - 1) std::printf(" %s", hwy::TargetName(t & -t));
  std::printf("; this CPU runs:");
  for (auto t : runnableTargets()) std::printf(" %s", hwy::TargetName(t));
  std::printf("; best: %s (%s)\n", cpufast::targetName(), cpufast::instructionSet());
#if HWY_ARCH_X86
  // Every x86 level, less those a build leaves out on purpose (VKROT_SIMD_SKIP, which sets
  // HWY_DISABLED_TARGETS: the sanitizer build).
  for (std::int64_t t : {HWY_AVX3, HWY_AVX2, HWY_SSE4, HWY_SSSE3}) {
    if ((HWY_DISABLED_TARGETS) & t)
      EXPECT_EQ(compiled & t, 0) << hwy::TargetName(t) << " is compiled in, though disabled";
    else
      EXPECT_NE(compiled & t, 0) << hwy::TargetName(t) << " is not compiled in";
  }
  EXPECT_NE(compiled & (HWY_SCALAR | HWY_EMU128), 0) << "no x86-64 baseline target compiled in";
  // Every x86-64 CPU runs the baseline, and the suite above must have run on it and on one
  // SIMD target at least (every x86-64 CPU of the last 15 years has SSSE3 or better).
  const auto run = runnableTargets();
  ASSERT_GE(run.size(), 2u);
  EXPECT_NE(run.back() & (HWY_SCALAR | HWY_EMU128), 0);
#endif
  const std::int64_t both = hwy::SupportedTargets() & cpufast::compiledTargets();
  EXPECT_EQ(runnableTargets().front(), both & -both) << "the best target is not tested first";
  EXPECT_STREQ(cpufast::targetName(), hwy::TargetName(both & -both))
      << "the fast path does not dispatch to the best target";
}

// ---------------------------------------------------------------- point kernels

// One point case against the reference and the oracle: in place == out of place, the
// reference's bits where promised, within 8 eps |p| of the exact result and of the reference.
// Elements whose reference result is not finite must be non-finite here too.
template <class P>
void checkPoints(Engine& fast, const std::string& label, const PointCase<P>& c) {
  const std::vector<P> out = c.run(fast), ref = c.run(cpuEngine());
  std::vector<P> inPlace = c.in;
  c.run(fast, 0, inPlace, inPlace);
  EXPECT_EQ(countDifferent(inPlace, out), 0u) << label << ": in place differs from out of place";
  if (c.bitExact()) {
    EXPECT_EQ(countDifferent(out, ref), 0u) << label << ": not the reference's bits";
  }
  PointAccuracy acc{label};
  std::size_t badAgreement = 0;
  for (std::size_t i = 0; i < c.in.size(); ++i) {
    if (!allFinite(xyz(ref[i])) || !allFinite(xyz(c.in[i]))) {
      badAgreement += allFinite(xyz(out[i]));
      continue;
    }
    acc.add(i, c.in[i], out[i], ref[i], c.exact(i));
  }
  EXPECT_EQ(badAgreement, 0u) << label << ": finite where the reference is not";
  acc.report();
}

template <class P>
void pointKernels(Engine& fast, const std::string& label) {
  for (PointKernel k : kPointKernels) {
    auto c = randomPointCase<P>(k, kCheckN, 3000 + int(k));
    const std::vector<P> special = specialPoints<P>();
    std::copy(special.begin(), special.end(), c.in.begin() + 20);
    c.in[10].x = kNaN;
    c.in[11].z = kInf;
    if (k == PointKernel::RotateEach) c.rots[12] = q(0, 0, 0, 0);
    if (k == PointKernel::RodriguesEach) {
      c.aa[12] = glm::vec4(0, 0, 0, 0);     // zero axis, zero angle: p unchanged
      c.aa[13] = glm::vec4(1, 2, 3, 3e5f);  // beyond the reduction: the scalar sin/cos path
      c.aa[14] = glm::vec4(0, 0, 1, kNaN);
      c.aa[15] = glm::vec4(0, 0, 0, 1);     // zero axis, non-zero angle: NaN
    }
    checkPoints<P>(fast, label + " " + name(k) + " " + layoutName<P>(), c);
  }
}

TEST_P(Isa, PointKernelsMatchTheReference) {
  pointKernels<glm::vec3>(cpuFastEngine(), label());
  pointKernels<glm::vec4>(cpuFastEngine(), label());
}

// ---------------------------------------------------------------- transform and de-skew

Pose randomPose(RandomData& rnd, double shift) {
  const glm::quat r = rnd.unitQuat();
  return Pose{ref::quatFromXyzw<double>(r.x, r.y, r.z, r.w), rnd.direction() * shift};
}

template <class P>
void transforms(const std::string& label) {
  RandomData rnd(3100);
  const std::vector<P> in = randomPoints<P>(rnd, kCheckN);
  const Pose pose = randomPose(rnd, 3.0), start = randomPose(rnd, 2.0);
  const Pose end{ref::multiply(start.rotation, ref::fromAxisAngle(rnd.direction(), 0.3)),
                 start.translation + rnd.direction() * 2.0};
  std::vector<float> tau(kCheckN);
  for (auto& u : tau) u = float(rnd.uniform(-0.5, 1.5));
  std::vector<P> out(kCheckN), ref(kCheckN);
  // Rigid: rotateUnit + t, the reference's bits.
  cpuFastEngine().transform(pose, ConstPointSpan(std::span<const P>(in)), PointSpan(std::span<P>(out)));
  cpuEngine().transform(pose, ConstPointSpan(std::span<const P>(in)), PointSpan(std::span<P>(ref)));
  EXPECT_EQ(countDifferent(out, ref), 0u) << label << " transform: not the reference's bits";
  // De-skew (both forms): within the bound of vkrot/engine.hpp of the exact pose, as is the
  // reference.
  for (bool rotateOnly : {false, true}) {
    cpuFastEngine().transformInterpolated(start, end, tau, ConstPointSpan(std::span<const P>(in)),
                                          PointSpan(std::span<P>(out)), rotateOnly);
    cpuEngine().transformInterpolated(start, end, tau, ConstPointSpan(std::span<const P>(in)),
                                      PointSpan(std::span<P>(ref)), rotateOnly);
    ErrorStats stats;
    std::size_t failures = 0;
    for (std::size_t i = 0; i < kCheckN; ++i) {
      const glm::dvec3 p = xyz(in[i]);
      const Pose at = interpolate(start, end, tau[i]);
      const glm::dvec3 exact = rotateOnly ? at.apply(p) - at.translation : at.apply(p);
      const double np = glm::length(p);
      const double bound =
          rotateOnly ? (8e-7 + 8 * kEps) * np
                     : (8e-7 + 8.5 * kEps) * np + 1.5 * kEps * glm::length(start.translation) +
                           2 * kEps * std::abs(tau[i]) *
                               glm::length(end.translation - start.translation);
      const double e = glm::length(xyz(out[i]) - exact), er = glm::length(xyz(ref[i]) - exact);
      stats.add(e / bound, i);
      if (!(e <= bound && er <= bound) && failures++ < 5) {
        ADD_FAILURE() << label << " deskew element " << i << ": " << e / bound << " of the bound"
                      << " (reference " << er / bound << ")";
      }
      if constexpr (sizeof(P) == 16) {
        EXPECT_EQ(out[i].w, in[i].w) << label << " w not kept";
      }
    }
    std::printf("[ measured ] %s deskew%s %s: %s\n", label.c_str(), rotateOnly ? " rotate-only" : "",
                layoutName<P>().c_str(), stats.summary("of the bound").c_str());
    EXPECT_EQ(failures, 0u) << label;
  }
}

TEST_P(Isa, TransformAndDeskewMatchTheReference) {
  transforms<glm::vec3>(label());
  transforms<glm::vec4>(label());
}

// ---------------------------------------------------------------- quaternion kernels

void slerps(const std::string& label) {
  for (SlerpPath path : {SlerpPath::Shortest, SlerpPath::Direct}) {
    SlerpBatch b = randomSlerps(kCheckN, 3200 + int(path), path);
    std::vector<glm::quat> out(kCheckN), ref(kCheckN);
    cpuFastEngine().slerp(b.q0, b.q1, b.t, out, path);
    cpuEngine().slerp(b.q0, b.q1, b.t, ref, path);
    std::vector<glm::quat> inPlace = b.q0;
    cpuFastEngine().slerp(inPlace, b.q1, b.t, inPlace, path);
    EXPECT_EQ(countDifferent(inPlace, out), 0u) << label << ": in place differs";
    SlerpAccuracy acc{label + (path == SlerpPath::Shortest ? " slerp shortest" : " slerp direct")};
    for (std::size_t i = 0; i < kCheckN; ++i) {
      acc.add(i, out[i], ref[i], slerpExact(b.q0[i], b.q1[i], b.t[i], path == SlerpPath::Shortest),
              b.t[i], path == SlerpPath::Shortest ? 1.0 : directConditioning(b.q0[i], b.q1[i]));
    }
    acc.report();
  }
  // Non-finite and degenerate elements give non-finite results there only.
  SlerpBatch b = randomSlerps(64, 3210, SlerpPath::Shortest);
  b.t[20] = kNaN;
  b.q0[21] = q(0, 0, 0, 0);
  std::vector<glm::quat> out(64);
  cpuFastEngine().slerp(b.q0, b.q1, b.t, out);
  for (std::size_t i = 0; i < out.size(); ++i)
    EXPECT_EQ(std::isfinite(out[i].w), i != 20 && i != 21) << label << " slerp element " << i;
  // One arc.
  RandomData rnd(3220);
  std::vector<float> t(kCheckN);
  for (auto& u : t) u = float(rnd.uniform(-0.5, 1.5));
  for (double angle : {1e-7, 0.5, kPi - 1e-6}) {
    auto [a, c] = rnd.slerpPair(angle, angle);
    std::vector<glm::quat> arc(kCheckN), ref(kCheckN);
    cpuFastEngine().slerp(a, c, t, arc);
    cpuEngine().slerp(a, c, t, ref);
    SlerpAccuracy acc{label + " slerp arc, rotation angle " + std::to_string(angle)};
    for (std::size_t i = 0; i < kCheckN; ++i) acc.add(i, arc[i], ref[i], slerpExact(a, c, t[i], true), t[i]);
    acc.report();
  }
}

void keyframes(const std::string& label) {
  RandomData rnd(3300);
  const std::vector<double> keyTimes{0.0, 0.5, 1.25, 2.0};
  std::vector<glm::dquat> rots;
  std::vector<Pose> poses;
  std::vector<glm::dvec3> trans;
  for (std::size_t k = 0; k < keyTimes.size(); ++k) {
    poses.push_back(randomPose(rnd, 1.5));
    rots.push_back(poses.back().rotation);
    trans.push_back(poses.back().translation);
  }
  std::vector<float> times(kCheckN);
  for (auto& u : times) u = float(rnd.uniform(0.0, 2.0));
  std::vector<glm::quat> out(kCheckN), ref(kCheckN);
  cpuFastEngine().slerpKeyframes(keyTimes, rots, times, out);
  cpuEngine().slerpKeyframes(keyTimes, rots, times, ref);
  SlerpAccuracy acc{label + " keyframe slerp"};
  std::size_t failures = 0;
  for (std::size_t i = 0; i < kCheckN; ++i) {
    const glm::dquat exact = keyframeSlerpExact(keyTimes, rots, times[i]);
    const double a = rotationAngleBetween(toDouble(out[i]), exact);
    const double n = std::abs(glm::length(toDouble(out[i])) - 1.0) / kEps;
    if (!(a <= 8e-7 && n <= kSlerpNormBoundEps) && failures++ < 5)
      ADD_FAILURE() << label << " keyframe slerp element " << i << ": " << a << " rad, norm " << n;
  }
  EXPECT_EQ(failures, 0u) << label;
  const std::vector<glm::vec3> in = randomPoints<glm::vec3>(rnd, kCheckN);
  std::vector<glm::vec3> pts(kCheckN);
  cpuFastEngine().transformInterpolated(keyTimes, poses, times, ConstPointSpan(std::span(in)),
                                        PointSpan(std::span(pts)));
  failures = 0;
  for (std::size_t i = 0; i < kCheckN; ++i) {
    const glm::dvec3 exact = deskewKeyframesExact(keyTimes, rots, trans, times[i], glm::dvec3(in[i]), false);
    std::size_t seg = 0;
    while (seg + 2 < keyTimes.size() && keyTimes[seg + 1] < times[i]) ++seg;
    const double bound = (1.6e-6 + 8.5 * kEps) * glm::length(glm::dvec3(in[i])) +
                         1.5 * kEps * glm::length(trans[seg]) +
                         2 * kEps * glm::length(trans[seg + 1] - trans[seg]);
    const double e = glm::length(glm::dvec3(pts[i]) - exact);
    if (!(e <= bound) && failures++ < 5)
      ADD_FAILURE() << label << " keyframe deskew element " << i << ": " << e / bound << " of the bound";
  }
  EXPECT_EQ(failures, 0u) << label;
}

void composes(const std::string& label) {
  RandomData rnd(3400);
  const auto a = randomQuats(rnd, kCheckN), b = randomQuats(rnd, kCheckN);
  std::vector<glm::quat> out(kCheckN), ref(kCheckN);
  for (bool right : {false, true}) {
    right ? cpuFastEngine().compose(a, b[0], out) : cpuFastEngine().compose(a, b, out);
    right ? cpuEngine().compose(a, b[0], ref) : cpuEngine().compose(a, b, ref);
    EXPECT_EQ(countDifferent(out, ref), 0u) << label << (right ? " compose right" : " compose each")
                                            << ": not the reference's bits";
    std::size_t failures = 0;
    for (std::size_t i = 0; i < kCheckN; ++i) {
      const glm::quat& bi = right ? b[0] : b[i];
      const glm::dquat exact = composeExact(a[i], bi), d = toDouble(out[i]);
      const double scale = glm::length(toDouble(a[i])) * glm::length(toDouble(bi)) * kEps;
      const double e = std::max({std::abs(d.x - exact.x), std::abs(d.y - exact.y),
                                 std::abs(d.z - exact.z), std::abs(d.w - exact.w)}) / scale;
      if (!(e <= kComposeBoundEps) && failures++ < 5)
        ADD_FAILURE() << label << " compose element " << i << ": " << e << " eps|a||b|";
    }
    EXPECT_EQ(failures, 0u) << label;
  }
}

TEST_P(Isa, QuatKernelsMatchTheReference) {
  slerps(label());
  keyframes(label());
  composes(label());
}

// ---------------------------------------------------------------- threads

// The inputs of every kernel, n elements each, made once for the binary.
struct ThreadInputs {
  template <class P>
  struct Points {
    std::vector<PointCase<P>> cases;  // one per point kernel
    std::vector<P> in;
    std::vector<float> tau;
    Pose start, end;
  };
  Points<glm::vec3> p3;
  Points<glm::vec4> p4;
  SlerpBatch slerps;
  std::vector<glm::quat> a, b;
};

template <class P>
ThreadInputs::Points<P> threadPoints(std::size_t n) {
  ThreadInputs::Points<P> p;
  for (PointKernel k : kPointKernels) p.cases.push_back(randomPointCase<P>(k, n, 3500 + int(k)));
  RandomData rnd(3510);
  p.in = randomPoints<P>(rnd, n);
  p.tau.resize(n);
  for (auto& u : p.tau) u = float(rnd.uniform(-0.5, 1.5));
  p.start = randomPose(rnd, 2.0);
  p.end = randomPose(rnd, 2.0);
  return p;
}

const ThreadInputs& threadInputs() {
  static const ThreadInputs inputs = [] {
    ThreadInputs t;
    t.p3 = threadPoints<glm::vec3>(kThreadsN);
    t.p4 = threadPoints<glm::vec4>(kThreadsN);
    t.slerps = randomSlerps(kThreadsN, 3520, SlerpPath::Shortest);
    RandomData rnd(3530);
    t.a = randomQuats(rnd, kThreadsN);
    t.b = randomQuats(rnd, kThreadsN);
    return t;
  }();
  return inputs;
}

// Every kernel on threadInputs(); the results concatenated.
std::vector<float> everyKernel(Engine& e) {
  const ThreadInputs& in = threadInputs();
  std::vector<float> all;
  auto append = [&](const auto& v) {
    const auto* f = reinterpret_cast<const float*>(v.data());
    all.insert(all.end(), f, f + v.size() * sizeof(v[0]) / sizeof(float));
  };
  auto points = [&]<class P>(const ThreadInputs::Points<P>& p) {
    for (const auto& c : p.cases) append(c.run(e));
    std::vector<P> out(p.in.size());
    e.transform(p.start, ConstPointSpan(std::span<const P>(p.in)), PointSpan(std::span<P>(out)));
    append(out);
    e.transformInterpolated(p.start, p.end, p.tau, ConstPointSpan(std::span<const P>(p.in)),
                            PointSpan(std::span<P>(out)));
    append(out);
  };
  points(in.p3);
  points(in.p4);
  const SlerpBatch& s = in.slerps;
  std::vector<glm::quat> out(s.t.size());
  e.slerp(s.q0, s.q1, s.t, out);
  append(out);
  e.slerp(s.q0[0], s.q1[0], s.t, out);
  append(out);
  e.compose(in.a, in.b, out);
  append(out);
  e.compose(in.a, in.b[0], out);
  append(out);
  return all;
}

TEST_P(Isa, SameBitsForEveryThreadCount) {
  Engine one = makeEngine(Backend::CpuFast, 1), two = makeEngine(Backend::CpuFast, 2),
         three = makeEngine(Backend::CpuFast, 3);
  const auto r1 = everyKernel(one);
  for (Engine* e : {&two, &three}) {
    const auto r = everyKernel(*e);
    ASSERT_EQ(r.size(), r1.size());
    std::size_t diff = 0;
    for (std::size_t i = 0; i < r.size(); ++i) diff += !sameFloat(r[i], r1[i]);
    EXPECT_EQ(diff, 0u) << label() << " " << e->describe() << ": " << diff << " of " << r.size()
                        << " floats differ from 1 thread";
  }
}

}  // namespace
}  // namespace vkrot::test
