// The rigid-transform (transform_rigid.comp) and de-skew (deskew.comp) kernels on the Vulkan
// device and on the CPU fast path (src/cpufast), against the float CPU backend and a
// long-double reference of the double poses
// (tests/support/double_reference.hpp), over seeded batches of >= 1 M points per layout, with
// the bounds Engine::transform / transformInterpolated state; their edge cases; argument
// checks; splitting into chunks; and far-from-origin data through Pose::offsetFor.
//
// Bounds (eps = FLT_EPSILON; derivations in src/include/vkrot/engine.hpp):
//   transform:              |p' - (R p + t)| <= 8 eps |p| + eps |t|
//   transformInterpolated:  <= (8e-7 + 8.5 eps) |p| + 1.5 eps |t0| + 2 eps |tau| |t1 - t0|
//   ... rotateOnly:         <= (8e-7 + 8 eps) |p|
// The device, the CPU fast path and the CPU backend must each meet the bound against the exact
// value, and agree with the CPU backend within it.
#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <limits>
#include <numbers>
#include <string>
#include <tuple>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <glm/common.hpp>

#include "support/checks.hpp"
#include "support/double_reference.hpp"
#include "support/engines.hpp"
#include "support/gpu_environment.hpp"
#include "support/random_data.hpp"
#include "vkrot/engine.hpp"
#include "vkrot/pose.hpp"

namespace vkrot::test {
namespace {

constexpr std::size_t kBatch = std::size_t(1) << 20;  // points per random batch
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr double kPi = std::numbers::pi;
constexpr double kSlerpRotation = 2 * kSlerpAngleBound;  // 3-D rotation angle of the slerp bound

// Three threads, so that the 2^20-point batches are split unevenly between them.
Engine& fastEngine() {
  static Engine engine = [] {
    EngineOptions options;
    options.backend = Backend::CpuFast;
    options.threads = 3;
    return Engine(options);
  }();
  return engine;
}

// ------------------------------------------------------------------ bounds

double rigidBound(const glm::dvec3& p, const glm::dvec3& t) {
  return kEps * (8 * glm::length(p) + glm::length(t));
}

double deskewBound(const glm::dvec3& p, const Pose& start, const Pose& end, double tau,
                   bool rotateOnly) {
  const double np = glm::length(p);
  if (rotateOnly) return (kSlerpRotation + 8 * kEps) * np;
  return (kSlerpRotation + 8.5 * kEps) * np + 1.5 * kEps * glm::length(start.translation) +
         2 * kEps * std::abs(tau) * glm::length(end.translation - start.translation);
}

// ------------------------------------------------------------------ data

// A rotation uniform over SO(3), in double.
glm::dquat randomRotation(RandomData& rnd) {
  std::normal_distribution<double> n;
  glm::dvec4 v;
  do v = {n(rnd.engine()), n(rnd.engine()), n(rnd.engine()), n(rnd.engine())};
  while (glm::length(v) < 1e-6);
  v = glm::normalize(v);
  return ref::quatFromXyzw(v.x, v.y, v.z, v.w);
}

// A uniform rotation and a translation of length log-uniform in [tLo, tHi].
Pose randomPose(RandomData& rnd, double tLo, double tHi) {
  return Pose{randomRotation(rnd), rnd.direction() * rnd.logUniform(tLo, tHi)};
}

// A pose whose rotation differs from `start`'s by `angle` radians about a random axis (its
// quaternion sign random, so the shortest-path flip is exercised) and whose translation differs
// by a random vector of length `shift`.
Pose endPose(RandomData& rnd, const Pose& start, double angle, double shift) {
  glm::dquat q = ref::multiply(start.rotation, ref::fromAxisAngle(rnd.direction(), angle));
  if (rnd.uniform(0, 1) < 0.5) q = -q;
  return Pose{q, start.translation + rnd.direction() * shift};
}

template <class P>
class TransformKernels : public GpuTest {};
using Layouts = ::testing::Types<glm::vec3, glm::vec4>;
class LayoutNames {
 public:
  template <class T>
  static std::string GetName(int) {
    return sizeof(T) == 12 ? "PackedXyz" : "Xyzw";
  }
};
TYPED_TEST_SUITE(TransformKernels, Layouts, LayoutNames);

template <class P>
std::string layoutName() {
  return LayoutNames::GetName<P>(0);
}

// ------------------------------------------------------------------ checking

// Errors of the device and of the CPU backend against the exact value, and between the two, as
// fractions of the per-point bound, and in a unit chosen by the test (e.g. eps (|p| + |t|)).
struct BoundCheck {
  explicit BoundCheck(std::string name, std::string unitName)
      : label(std::move(name)), unit(std::move(unitName)) {}
  std::string label, unit;
  ErrorStats device, cpu, deviceVsCpu, deviceUnits, cpuUnits;
  std::size_t failures = 0;

  // unitScale > 0 converts the error to `unit`.
  void add(std::size_t i, const glm::dvec3& dev, const glm::dvec3& ref, const glm::dvec3& exact,
           double bound, double unitScale) {
    const double ed = glm::length(dev - exact), ec = glm::length(ref - exact);
    const double edc = glm::length(dev - ref);
    auto frac = [&](double e) { return bound > 0 ? e / bound : (e == 0 ? 0.0 : INFINITY); };
    device.add(frac(ed), i);
    cpu.add(frac(ec), i);
    deviceVsCpu.add(frac(edc), i);
    if (unitScale > 0) {
      deviceUnits.add(ed / unitScale, i);
      cpuUnits.add(ec / unitScale, i);
    }
    if (!(frac(ed) <= 1 && frac(ec) <= 1 && frac(edc) <= 1) && failures++ < 5) {
      ADD_FAILURE() << label << " element " << i << ": device error " << ed << ", CPU error " << ec
                    << ", device vs CPU " << edc << " (bound " << bound << "); exact (" << exact.x
                    << ", " << exact.y << ", " << exact.z << ")";
    }
  }

  void report() const {
    std::printf(
        "[ measured ] %s: device max %.3g %s (mean %.3g), %.3g of the bound; cpu max %.3g "
        "%s, %.3g of the bound; device vs cpu max %.3g of the bound; %zu points\n",
        label.c_str(), deviceUnits.max, unit.c_str(), deviceUnits.mean(), device.max, cpuUnits.max,
        unit.c_str(), cpu.max, deviceVsCpu.max, device.count);
    EXPECT_EQ(failures, 0u) << label;
  }
};

// The results of one call on each backend.
template <class P>
struct Results {
  std::vector<P> dev, cpu, fast;
};

// Runs `run` (engine, in, out) out of place and in place on the device and on the CPU fast
// path, and out of place on the CPU backend; checks that in place equals out of place bit for
// bit and that w is copied through; returns the device, CPU and fast-path results.
template <class P, class Run>
Results<P> runBoth(const std::string& label, const std::vector<P>& in, Run&& run) {
  Results<P> r{std::vector<P>(in.size()), std::vector<P>(in.size()), std::vector<P>(in.size())};
  run(cpuEngine(), ConstPointSpan(std::span<const P>(in)), PointSpan(std::span<P>(r.cpu)));
  for (auto [engine, out, name] : {std::tuple{GpuEnvironment::engine(), &r.dev, "device"},
                                   std::tuple{&fastEngine(), &r.fast, "cpu-fast"}}) {
    std::vector<P> inPlace = in;
    run(*engine, ConstPointSpan(std::span<const P>(in)), PointSpan(std::span<P>(*out)));
    run(*engine, ConstPointSpan(std::span<const P>(inPlace)), PointSpan(std::span<P>(inPlace)));
    // (memcmp's pointers must not be null, even for 0 bytes: empty vectors are skipped.)
    EXPECT_TRUE(in.empty() ||
                std::memcmp(inPlace.data(), out->data(), out->size() * sizeof(P)) == 0)
        << label << ": " << name << ": in-place result differs from out-of-place";
  }
  if constexpr (sizeof(P) == 16) {
    std::size_t bad = 0;
    for (std::size_t i = 0; i < in.size(); ++i) {
      for (const auto* v : {&r.dev, &r.cpu, &r.fast}) bad += std::memcmp(&(*v)[i].w, &in[i].w, 4) != 0;
    }
    EXPECT_EQ(bad, 0u) << label << ": w was not copied through";
  }
  return r;
}

auto rigid(const Pose& pose) {
  return [pose](Engine& e, ConstPointSpan in, PointSpan out) {
    if (in.data() == out.data()) {
      e.transform(pose, out);
    } else {
      e.transform(pose, in, out);
    }
  };
}

auto deskew(const Pose& start, const Pose& end, const std::vector<float>& tau, bool rotateOnly) {
  return [&start, &end, &tau, rotateOnly](Engine& e, ConstPointSpan in, PointSpan out) {
    if (in.data() == out.data()) {
      e.transformInterpolated(start, end, tau, out, rotateOnly);
    } else {
      e.transformInterpolated(start, end, tau, in, out, rotateOnly);
    }
  };
}

// transform(pose) on both backends against rigidExact, with the bound of Engine::transform.
// The unit of the printed maxima is eps (|p| + |t|).
template <class P>
void checkRigid(const std::string& label, const std::vector<P>& in, const Pose& pose,
                bool report = true) {
  auto [dev, cpu, fast] = runBoth<P>(label, in, rigid(pose));
  BoundCheck acc{label, "eps*(|p|+|t|)"}, accFast{label + " [cpu-fast as device]", "eps*(|p|+|t|)"};
  const double nt = glm::length(pose.translation);
  for (std::size_t i = 0; i < in.size(); ++i) {
    const glm::dvec3 p = xyz(in[i]);
    const glm::dvec3 exact = rigidExact(pose.rotation, pose.translation, p);
    acc.add(i, xyz(dev[i]), xyz(cpu[i]), exact, rigidBound(p, pose.translation),
            kEps * (glm::length(p) + nt));
    accFast.add(i, xyz(fast[i]), xyz(cpu[i]), exact, rigidBound(p, pose.translation),
                kEps * (glm::length(p) + nt));
  }
  if (report) {
    acc.report();
    accFast.report();
  } else {
    EXPECT_EQ(acc.failures, 0u) << label;
    EXPECT_EQ(accFast.failures, 0u) << label << " (cpu-fast)";
  }
}

// transformInterpolated on both backends against interpolatedExact. `bound` overrides the
// per-point bound (e.g. a tighter one at the endpoints). The printed unit is |p| + |t0| + |tau
// (t1 - t0)| (for rotateOnly: |p|, so the maxima read as radians of rotation error).
using DeskewBoundFn = std::function<double(const glm::dvec3& p, double tau)>;
template <class P>
void checkDeskew(const std::string& label, const std::vector<P>& in, const Pose& start,
                 const Pose& end, const std::vector<float>& tau, bool rotateOnly,
                 bool report = true, DeskewBoundFn bound = {}) {
  auto [dev, cpu, fast] = runBoth<P>(label, in, deskew(start, end, tau, rotateOnly));
  const char* unit = rotateOnly ? "|p|" : "(|p|+|t0|+|tau||t1-t0|)";
  BoundCheck acc{label, unit}, accFast{label + " [cpu-fast as device]", unit};
  const double nt0 = glm::length(start.translation);
  const double nd = glm::length(end.translation - start.translation);
  for (std::size_t i = 0; i < in.size(); ++i) {
    const glm::dvec3 p = xyz(in[i]);
    const double u = tau[i];
    const glm::dvec3 exact = interpolatedExact(start.rotation, start.translation, end.rotation,
                                               end.translation, u, p, rotateOnly);
    const double b = bound ? bound(p, u) : deskewBound(p, start, end, u, rotateOnly);
    const double scale = rotateOnly ? glm::length(p) : glm::length(p) + nt0 + std::abs(u) * nd;
    acc.add(i, xyz(dev[i]), xyz(cpu[i]), exact, b, scale);
    accFast.add(i, xyz(fast[i]), xyz(cpu[i]), exact, b, scale);
  }
  if (report) {
    acc.report();
    accFast.report();
  } else {
    EXPECT_EQ(acc.failures, 0u) << label;
    EXPECT_EQ(accFast.failures, 0u) << label << " (cpu-fast)";
  }
}

// Element k of the input is non-finite: its result must be non-finite on both backends, and
// only its.
template <class P>
void expectOnlyElementNonFinite(const std::string& label, const std::vector<P>& dev,
                                const std::vector<P>& cpu, std::size_t k) {
  for (std::size_t i = 0; i < dev.size(); ++i) {
    EXPECT_EQ(allFinite(xyz(dev[i])), i != k) << label << ": device, element " << i;
    EXPECT_EQ(allFinite(xyz(cpu[i])), i != k) << label << ": CPU, element " << i;
  }
}

// ================================================================== rigid transform

TYPED_TEST(TransformKernels, RigidRandom) {
  using P = TypeParam;
  RandomData rnd(1101);
  const auto in = randomPoints<P>(rnd, kBatch);
  // The rotation alone (t = 0): the rotate bound, in eps |p|.
  checkRigid<P>("transform_rigid " + layoutName<P>() + ", t = 0", in,
                Pose{randomRotation(rnd), glm::dvec3(0.0)});
  // A translation of 100 m, comparable to the points.
  checkRigid<P>("transform_rigid " + layoutName<P>() + ", |t| = 100", in,
                randomPose(rnd, 100, 100));
}

TYPED_TEST(TransformKernels, RigidTranslationScales) {
  using P = TypeParam;
  RandomData rnd(1102);
  const auto in = randomPoints<P>(rnd, 1 << 17);
  for (double nt : {1e-6, 1e-2, 1.0, 1e3, 1e6}) {
    checkRigid<P>("transform_rigid " + layoutName<P>() + ", |t| = " + std::to_string(nt), in,
                  randomPose(rnd, nt, nt));
  }
}

TYPED_TEST(TransformKernels, RigidEdgeCases) {
  using P = TypeParam;
  RandomData rnd(1103);
  auto in = randomPoints<P>(rnd, 1000);
  for (const auto& p : specialPoints<P>()) in.push_back(p);
  const double h = std::sqrt(0.5);
  const glm::dvec3 t(1.5, -2.25, 1e3);
  const std::vector<std::pair<const char*, Pose>> cases{
      {"identity", Pose::identity()},
      {"translation only", Pose{ref::quatFromWxyz(1.0, 0.0, 0.0, 0.0), t}},
      {"180 about x", Pose{ref::quatFromWxyz(0.0, 1.0, 0.0, 0.0), t}},
      {"180 about y", Pose{ref::quatFromWxyz(0.0, 0.0, 1.0, 0.0), t}},
      {"180 about z", Pose{ref::quatFromWxyz(0.0, 0.0, 0.0, 1.0), t}},
      {"-identity", Pose{ref::quatFromWxyz(-1.0, 0.0, 0.0, 0.0), t}},
      {"90 about z", Pose{ref::quatFromWxyz(h, 0.0, 0.0, h), t}},
      {"1e-7 rad", Pose{ref::fromAxisAngle(glm::dvec3(1, 2, 3), 1e-7), t}},
      {"non-unit rotation (norm 1e-3)", Pose{ref::quatFromWxyz(1e-3, 2e-3, 0.0, -1e-3), t}},
      {"non-unit rotation (norm 1e20)", Pose{ref::quatFromWxyz(3e20, 1e20, -2e20, 0.5e20), t}},
      {"huge translation", Pose{randomRotation(rnd), glm::dvec3(1e30, -1e30, 3e29)}},
  };
  for (const auto& [name, pose] : cases) {
    checkRigid<P>(std::string("transform_rigid ") + name, in, pose, false);
  }
  // The identity leaves every point unchanged (-0 may come back as +0).
  std::vector<P> out(in.size());
  this->gpu().transform(Pose::identity(), ConstPointSpan(std::span<const P>(in)),
                        PointSpan(std::span<P>(out)));
  for (std::size_t i = 0; i < in.size(); ++i)
    EXPECT_TRUE(in[i] == out[i]) << "identity changed point " << i;
  // t = -R p maps p to (about) the origin: the cancellation stays within the bound.
  const Pose r{randomRotation(rnd), glm::dvec3(0.0)};
  std::vector<P> one{makePoint<P>(glm::vec3(123.25f, -7.5f, 0.125f), 1)};
  const Pose back{r.rotation, -r.rotate(xyz(one[0]))};
  checkRigid<P>("transform_rigid cancelling translation", one, back, false);
}

TYPED_TEST(TransformKernels, RigidWithoutTranslationIsRotate) {
  // transform({q, 0}) and rotate(q) use the same rotation formula on the same float quaternion:
  // equal values (== treats -0 and +0 alike), on the device and on the CPU.
  using P = TypeParam;
  RandomData rnd(1104);
  const auto in = randomPoints<P>(rnd, 100000);
  const glm::quat qf = rnd.unitQuat();
  const Pose pose{ref::quatFromXyzw<double>(qf.x, qf.y, qf.z, qf.w), glm::dvec3(0.0)};
  for (Engine* e : {GpuEnvironment::engine(), &cpuEngine()}) {
    std::vector<P> a(in.size()), b(in.size());
    e->rotate(qf, ConstPointSpan(std::span<const P>(in)), PointSpan(std::span<P>(a)));
    e->transform(pose, ConstPointSpan(std::span<const P>(in)), PointSpan(std::span<P>(b)));
    std::size_t differ = 0;
    for (std::size_t i = 0; i < in.size(); ++i) differ += !(a[i] == b[i]);
    EXPECT_EQ(differ, 0u) << e->describe();
  }
}

TYPED_TEST(TransformKernels, RigidNonFiniteElement) {
  using P = TypeParam;
  RandomData rnd(1105);
  const Pose pose = randomPose(rnd, 1, 10);
  for (float bad : {kNaN, kInf, -kInf}) {
    auto in = randomPoints<P>(rnd, 300);
    in[150].y = bad;
    auto [dev, cpu, fast] = runBoth<P>("transform_rigid non-finite point", in, rigid(pose));
    expectOnlyElementNonFinite<P>("transform_rigid non-finite point", dev, cpu, 150);
    expectOnlyElementNonFinite<P>("transform_rigid non-finite point (cpu-fast)", fast, cpu, 150);
    in[150].y = 0;
    checkRigid<P>("transform_rigid next to a non-finite point", in, pose, false);
  }
}

TYPED_TEST(TransformKernels, RigidSizes) {
  using P = TypeParam;
  RandomData rnd(1106);
  const Pose pose = randomPose(rnd, 1, 10);
  for (std::size_t n : {0u, 1u, 63u, 64u, 65u, 255u, 256u, 257u}) {
    checkRigid<P>("transform_rigid N=" + std::to_string(n), randomPoints<P>(rnd, n), pose, false);
  }
}

// ================================================================== de-skew

std::vector<float> randomTau(RandomData& rnd, std::size_t n, double lo = -0.5, double hi = 1.5) {
  std::vector<float> tau(n);
  for (auto& u : tau) u = float(rnd.uniform(lo, hi));
  return tau;
}

TYPED_TEST(TransformKernels, DeskewRandom) {
  // A scan-like motion: 0.3 rad and 2 m between the start and end poses, 100 m points.
  using P = TypeParam;
  RandomData rnd(1201);
  const auto in = randomPoints<P>(rnd, kBatch);
  const auto tau = randomTau(rnd, kBatch);
  const Pose start = randomPose(rnd, 10, 10);
  const Pose end = endPose(rnd, start, 0.3, 2.0);
  checkDeskew<P>("deskew " + layoutName<P>() + ", 0.3 rad, 2 m, tau in [-0.5, 1.5]", in, start, end,
                 tau, false);
  checkDeskew<P>("deskew rotateOnly " + layoutName<P>() + ", 0.3 rad", in, start, end, tau, true);
}

TYPED_TEST(TransformKernels, DeskewArcs) {
  using P = TypeParam;
  RandomData rnd(1202);
  const std::size_t n = 1 << 17;
  const auto in = randomPoints<P>(rnd, n);
  const auto tau = randomTau(rnd, n);
  for (double angle : {1e-7, 1e-4, 0.05, 1.0, 2.5, kPi - 1e-6}) {
    for (double shift : {0.0, 1e-3, 5.0, 1e4}) {
      const Pose start = randomPose(rnd, 1e-2, 1e3);
      const Pose end = endPose(rnd, start, angle, shift);
      const std::string name = "deskew " + layoutName<P>() + ", angle " + std::to_string(angle) +
                               ", shift " + std::to_string(shift);
      checkDeskew<P>(name, in, start, end, tau, false, shift == 5.0);
    }
    const Pose start = randomPose(rnd, 1, 1);
    checkDeskew<P>("deskew rotateOnly, angle " + std::to_string(angle), in, start,
                   endPose(rnd, start, angle, 1.0), tau, true, false);
  }
}

TYPED_TEST(TransformKernels, DeskewEndpointsReproduceThePoses) {
  // tau = 0 is the start pose and tau = 1 the end pose, as accurately as a rigid transform: the
  // slerp weights are then (about) 1 and 0, so the bound is the deskew bound without its slerp
  // term, 8.5 eps |p| + 1.5 eps |t0| + 2 eps |t1 - t0| — and the device agrees with transform()
  // within the two bounds.
  using P = TypeParam;
  RandomData rnd(1203);
  const std::size_t n = 100000;
  const auto in = randomPoints<P>(rnd, n);
  const Pose start = randomPose(rnd, 10, 1e3);
  const Pose end = endPose(rnd, start, 0.7, 3.0);
  const double nt0 = glm::length(start.translation);
  const double nd = glm::length(end.translation - start.translation);
  const DeskewBoundFn endpointBound = [&](const glm::dvec3& p, double tau) {
    return 8.5 * kEps * glm::length(p) + 1.5 * kEps * nt0 + 2 * kEps * std::abs(tau) * nd;
  };
  for (float u : {0.0f, 1.0f}) {
    const std::vector<float> tau(n, u);
    checkDeskew<P>("deskew at tau = " + std::to_string(int(u)) + " " + layoutName<P>(), in, start,
                   end, tau, false, true, endpointBound);
    const Pose& pose = u == 0 ? start : end;
    std::vector<P> viaDeskew(n), viaTransform(n);
    this->gpu().transformInterpolated(start, end, tau, ConstPointSpan(std::span<const P>(in)),
                                      PointSpan(std::span<P>(viaDeskew)));
    this->gpu().transform(pose, ConstPointSpan(std::span<const P>(in)),
                          PointSpan(std::span<P>(viaTransform)));
    std::size_t far = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const glm::dvec3 p = xyz(in[i]);
      far += !(glm::length(xyz(viaDeskew[i]) - xyz(viaTransform[i])) <=
               endpointBound(p, u) + rigidBound(p, pose.translation));
    }
    EXPECT_EQ(far, 0u) << "deskew at tau = " << u << " vs transform of that pose";
  }
}

TYPED_TEST(TransformKernels, DeskewIdenticalAndAntipodalPoses) {
  // Identical rotations (Omega = 0) and q1 = -q0 (the same rotation: the shortest path flips it
  // back, Omega = 0 again): R(tau) is the start rotation for every tau, to rigid accuracy, and
  // only the translation moves.
  using P = TypeParam;
  RandomData rnd(1204);
  const std::size_t n = 200000;
  const auto in = randomPoints<P>(rnd, n);
  const auto tau = randomTau(rnd, n);
  const Pose start = randomPose(rnd, 1, 100);
  const double nt0 = glm::length(start.translation);
  for (bool antipodal : {false, true}) {
    for (double shift : {0.0, 10.0}) {
      Pose end{antipodal ? -start.rotation : start.rotation,
               start.translation + rnd.direction() * shift};
      const double nd = shift;
      const DeskewBoundFn rigidLike = [&](const glm::dvec3& p, double u) {
        return 8.5 * kEps * glm::length(p) + 1.5 * kEps * nt0 + 2 * kEps * std::abs(u) * nd;
      };
      const std::string name = std::string("deskew ") + (antipodal ? "antipodal" : "identical") +
                               " rotations, shift " + std::to_string(shift) + " " + layoutName<P>();
      checkDeskew<P>(name, in, start, end, tau, false, shift != 0, rigidLike);
    }
  }
  // Identical poses: the result is transform(start) to within both bounds.
  std::vector<P> a(n), b(n);
  this->gpu().transformInterpolated(start, start, tau, ConstPointSpan(std::span<const P>(in)),
                                    PointSpan(std::span<P>(a)));
  this->gpu().transform(start, ConstPointSpan(std::span<const P>(in)), PointSpan(std::span<P>(b)));
  std::size_t far = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const glm::dvec3 p = xyz(in[i]);
    far +=
        !(glm::length(xyz(a[i]) - xyz(b[i])) <= 2 * rigidBound(p, start.translation) + kEps * nt0);
  }
  EXPECT_EQ(far, 0u);
}

TYPED_TEST(TransformKernels, DeskewRotateOnlyIgnoresTranslations) {
  // rotateOnly gives the same values as the full kernel with both translations zero, and w
  // (checked by runBoth) is copied through.
  using P = TypeParam;
  RandomData rnd(1205);
  const std::size_t n = 100000;
  const auto in = randomPoints<P>(rnd, n, 1e-3, 1);  // unit-ish normals and smaller
  const auto tau = randomTau(rnd, n, 0, 1);
  const Pose start = randomPose(rnd, 1e3, 1e5);
  const Pose end = endPose(rnd, start, 0.2, 50);
  const Pose start0{start.rotation, glm::dvec3(0.0)}, end0{end.rotation, glm::dvec3(0.0)};
  for (Engine* e : {GpuEnvironment::engine(), &cpuEngine()}) {
    std::vector<P> a(n), b(n);
    e->transformInterpolated(start, end, tau, ConstPointSpan(std::span<const P>(in)),
                             PointSpan(std::span<P>(a)), true);
    e->transformInterpolated(start0, end0, tau, ConstPointSpan(std::span<const P>(in)),
                             PointSpan(std::span<P>(b)));
    std::size_t differ = 0;
    for (std::size_t i = 0; i < n; ++i) differ += !(a[i] == b[i]);
    EXPECT_EQ(differ, 0u) << e->describe();
  }
  checkDeskew<P>("deskew rotateOnly, normals, tau in [0, 1] " + layoutName<P>(), in, start, end,
                 tau, true);
}

TYPED_TEST(TransformKernels, DeskewNonFiniteElement) {
  using P = TypeParam;
  RandomData rnd(1206);
  const Pose start = randomPose(rnd, 1, 10);
  const Pose end = endPose(rnd, start, 0.5, 1.0);
  const auto good = randomPoints<P>(rnd, 300);
  const auto goodTau = randomTau(rnd, 300);
  for (bool rotateOnly : {false, true}) {
    for (float bad : {kNaN, kInf, -kInf}) {
      auto in = good;
      auto tau = goodTau;
      in[100].z = bad;
      tau[200] = bad;
      auto [dev, cpu, fast] =
          runBoth<P>("deskew non-finite", in, deskew(start, end, tau, rotateOnly));
      for (std::size_t i = 0; i < in.size(); ++i) {
        const bool expectFinite = i != 100 && i != 200;
        EXPECT_EQ(allFinite(xyz(dev[i])), expectFinite)
            << "device, element " << i << ", bad " << bad;
        EXPECT_EQ(allFinite(xyz(fast[i])), expectFinite)
            << "cpu-fast, element " << i << ", bad " << bad;
        EXPECT_EQ(allFinite(xyz(cpu[i])), expectFinite) << "CPU, element " << i << ", bad " << bad;
      }
    }
  }
  // The neighbours are as accurate as ever.
  auto in = good;
  auto tau = goodTau;
  in[100].z = kNaN;
  tau[200] = kNaN;
  std::vector<P> dev(in.size());
  this->gpu().transformInterpolated(start, end, tau, ConstPointSpan(std::span<const P>(in)),
                                    PointSpan(std::span<P>(dev)));
  for (std::size_t i = 0; i < in.size(); ++i) {
    if (i == 100 || i == 200) continue;
    const glm::dvec3 p = xyz(in[i]);
    const glm::dvec3 exact = interpolatedExact(start.rotation, start.translation, end.rotation,
                                               end.translation, tau[i], p);
    EXPECT_LE(glm::length(xyz(dev[i]) - exact), deskewBound(p, start, end, tau[i], false)) << i;
  }
}

TYPED_TEST(TransformKernels, DeskewSizes) {
  using P = TypeParam;
  RandomData rnd(1207);
  const Pose start = randomPose(rnd, 1, 10);
  const Pose end = endPose(rnd, start, 0.1, 1.0);
  for (std::size_t n : {0u, 1u, 63u, 64u, 65u, 255u, 256u, 257u}) {
    checkDeskew<P>("deskew N=" + std::to_string(n), randomPoints<P>(rnd, n), start, end,
                   randomTau(rnd, n), false, false);
  }
}

// ================================================================== far from the origin

// Double points near o ~ (4e6, 4e6, 300) m (map coordinates, where a float step is 0.25 m),
// shifted by o in double before they become float (r = float(p - o)); the device then only
// rotates r and the host adds o' = R o + t in double (Pose::offsetFor). Against the pose applied
// to p in long double: |r| <= 200 m, so the error is <= 8.5 eps |r| (the rotation bound plus
// rounding r to float) ~ 2e-4 m, far inside the 1 mm asked for.
TYPED_TEST(TransformKernels, FarFromOriginThroughAnOffset) {
  using P = TypeParam;
  RandomData rnd(1301);
  const glm::dvec3 center(4.0123456789e6, 3.9876543210e6, 312.5);
  std::vector<glm::dvec3> points(kBatch);
  for (auto& p : points) {
    p = center + glm::dvec3(rnd.uniform(-200, 200), rnd.uniform(-200, 200), rnd.uniform(-20, 20));
  }
  const glm::dvec3 o = glm::round(center);
  const Pose pose{randomRotation(rnd), glm::dvec3(-3.2e6, 1.5e5, 42.125)};
  const OffsetPose shifted = pose.offsetFor(o);
  EXPECT_EQ(shifted.local.translation, glm::dvec3(0.0));

  std::vector<P> r(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) r[i] = makePoint<P>(glm::vec3(points[i] - o), 1);
  std::vector<P> naive(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) naive[i] = makePoint<P>(glm::vec3(points[i]), 1);
  this->gpu().transform(shifted.local, PointSpan(std::span<P>(r)));
  this->gpu().transform(pose, PointSpan(std::span<P>(naive)));

  ErrorStats metres, relative, naiveMetres;
  std::size_t failures = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const glm::dvec3 exact = rigidExact(pose.rotation, pose.translation, points[i]);
    const glm::dvec3 got = shifted.outputOffset + xyz(r[i]);
    const double e = glm::length(got - exact);
    const double nr = glm::length(points[i] - o);
    metres.add(e, i);
    relative.add(e / (kEps * nr), i);
    naiveMetres.add(glm::length(xyz(naive[i]) - exact), i);
    if (!(e <= 1e-3 && e <= 8.5 * kEps * nr + 1e-9) && failures++ < 5) {
      ADD_FAILURE() << "point " << i << ": error " << e << " m, |r| = " << nr << " m";
    }
  }
  std::printf(
      "[ measured ] far from origin (|o| = %.3g m, |r| <= 200 m) %s: through the offset max "
      "%.3g m (%.3g eps*|r|), mean %.3g m; float points without an offset: max %.3g m\n",
      glm::length(o), layoutName<P>().c_str(), metres.max, relative.max, metres.mean(),
      naiveMetres.max);
  EXPECT_EQ(failures, 0u);
}

// De-skew of sensor-frame points (|p| <= 100 m) with poses whose translations are map
// coordinates near 4e6 m: the output is kept relative to o' = t0 (Pose::offsetFor(0, o') on
// both poses: local translations 0 and t1 - t0), and o' added back in double. With a zero input
// offset the shift is exact for every tau (it only moves the translations). Error against the
// long-double interpolated pose: the deskew bound with |t0| -> 0, <= 1 mm.
TYPED_TEST(TransformKernels, FarFromOriginDeskew) {
  using P = TypeParam;
  RandomData rnd(1302);
  const std::size_t n = 1 << 18;
  const auto in = randomPoints<P>(rnd, n, 0.5, 100);
  const auto tau = randomTau(rnd, n, 0, 1);
  const Pose start{randomRotation(rnd), glm::dvec3(4.0123456789e6, 3.9876543210e6, 312.5)};
  const Pose end = endPose(rnd, start, 0.15, 1.7);
  const glm::dvec3 o = glm::round(start.translation);
  const OffsetPose s = start.offsetFor(glm::dvec3(0.0), o), e = end.offsetFor(glm::dvec3(0.0), o);
  std::vector<P> out(n);
  this->gpu().transformInterpolated(s.local, e.local, tau, ConstPointSpan(std::span<const P>(in)),
                                    PointSpan(std::span<P>(out)));
  ErrorStats metres;
  std::size_t failures = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const glm::dvec3 p = xyz(in[i]);
    const glm::dvec3 exact = interpolatedExact(start.rotation, start.translation, end.rotation,
                                               end.translation, tau[i], p);
    const double err = glm::length(o + xyz(out[i]) - exact);
    metres.add(err, i);
    const double bound = deskewBound(p, s.local, e.local, tau[i], false) + 1e-9;
    if (!(err <= 1e-3 && err <= bound) && failures++ < 5) {
      ADD_FAILURE() << "point " << i << ": error " << err << " m (bound " << bound << ")";
    }
  }
  std::printf(
      "[ measured ] far-from-origin deskew %s (|t| ~ 5.6e6 m, |p| <= 100 m): max %.3g m, "
      "mean %.3g m\n",
      layoutName<P>().c_str(), metres.max, metres.mean());
  EXPECT_EQ(failures, 0u);
}

// ================================================================== chunks and arguments

// The CPU fast path computes every element on its own: the thread count and where a call
// starts (the position of an element within its SIMD vector) change no bit.
TYPED_TEST(TransformKernels, FastPathSameBitsForEveryThreadCountAndPosition) {
  using P = TypeParam;
  RandomData rnd(1450);
  const std::size_t n = 300007;  // split over the threads, partial vectors at the ends
  const auto in = randomPoints<P>(rnd, n);
  const auto tau = randomTau(rnd, n);
  const Pose start = randomPose(rnd, 1, 10);
  const Pose end = endPose(rnd, start, 0.4, 2.0);
  auto engineWith = [](unsigned threads) {
    EngineOptions options;
    options.backend = Backend::CpuFast;
    options.threads = threads;
    return Engine(options);
  };
  Engine one = engineWith(1), two = engineWith(2), three = engineWith(3);
  for (int kernel = 0; kernel < 3; ++kernel) {
    SCOPED_TRACE(kernel == 0 ? "transform" : kernel == 1 ? "deskew" : "deskew rotateOnly");
    auto call = [&](Engine& e, std::size_t offset, std::size_t m) {
      std::vector<P> out(m);
      const ConstPointSpan src(std::span<const P>(in).subspan(offset, m));
      if (kernel == 0) {
        e.transform(start, src, PointSpan(std::span<P>(out)));
      } else {
        e.transformInterpolated(start, end, std::span<const float>(tau).subspan(offset, m), src,
                                PointSpan(std::span<P>(out)), kernel == 2);
      }
      return out;
    };
    const auto r1 = call(one, 0, n);
    for (Engine* e : {&two, &three}) {
      const auto r = call(*e, 0, n);
      EXPECT_EQ(0, std::memcmp(r.data(), r1.data(), n * sizeof(P))) << e->describe();
    }
    for (std::size_t offset : {1u, 2u, 3u, 5u, 17u}) {
      const std::size_t m = 1000;
      const auto r = call(two, offset, m);
      EXPECT_EQ(0, std::memcmp(r.data(), r1.data() + offset, m * sizeof(P))) << "offset " << offset;
    }
  }
}


class TransformChunks : public GpuTest {};

TEST_F(TransformChunks, SameBitsWhenSplit) {
  // Tiny limits (4096-byte bindings, 3 workgroups of 64) split the calls into many chunks; tau
  // (4-byte elements) and the points (12 or 16) must stay in step.
  auto options = GpuEnvironment::options();
  options.maxStorageBufferRange = 4096;
  options.maxWorkGroupCount = 3;
  Engine small(options);
  RandomData rnd(1401);
  const Pose start = randomPose(rnd, 1, 10);
  const Pose end = endPose(rnd, start, 0.4, 2.0);
  for (std::size_t n : {1u, 191u, 192u, 193u, 1000u, 5000u}) {
    SCOPED_TRACE("N = " + std::to_string(n));
    const auto p3 = randomPoints<glm::vec3>(rnd, n);
    const auto p4 = randomPoints<glm::vec4>(rnd, n);
    const auto tau = randomTau(rnd, n);
    auto same = [&](auto&& run, const auto& in) {
      auto a = in, b = in;
      run(gpu(), a);
      run(small, b);
      EXPECT_EQ(0, std::memcmp(a.data(), b.data(), a.size() * sizeof(a[0])));
    };
    same([&](Engine& e, auto& o) { e.transform(start, o); }, p3);
    same([&](Engine& e, auto& o) { e.transform(start, o); }, p4);
    same([&](Engine& e, auto& o) { e.transformInterpolated(start, end, tau, o); }, p3);
    same([&](Engine& e, auto& o) { e.transformInterpolated(start, end, tau, o, true); }, p4);
  }
}

class TransformArguments : public ::testing::TestWithParam<Backend> {
 protected:
  void SetUp() override {
    if (GetParam() == Backend::Vulkan) {
      ASSERT_NE(GpuEnvironment::engine(), nullptr) << GpuEnvironment::setupError();
    }
    GpuEnvironment::takeMessages();
  }
  void TearDown() override {
    for (const auto& m : GpuEnvironment::takeMessages()) ADD_FAILURE() << "validation: " << m.text;
  }
  Engine& engine() {
    return GetParam() == Backend::Vulkan ? *GpuEnvironment::engine() : cpuEngine();
  }
};

INSTANTIATE_TEST_SUITE_P(Backends, TransformArguments,
                         ::testing::Values(Backend::Vulkan, Backend::Cpu),
                         [](const auto& info) { return std::string(toString(info.param)); });

template <class Fn>
void expectInvalid(Fn&& fn, const std::string& text) {
  try {
    fn();
    ADD_FAILURE() << "no vkrot::Error thrown; expected one containing '" << text << "'";
  } catch (const Error& e) {
    EXPECT_EQ(static_cast<int>(e.kind()), static_cast<int>(Error::Kind::InvalidArgument))
        << e.what();
    EXPECT_THAT(e.what(), ::testing::HasSubstr(text));
  }
}

TEST_P(TransformArguments, RejectedBeforeAnyWork) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<glm::vec3> p(10, glm::vec3(1, 2, 3)), p9(9);
  std::vector<glm::vec4> p4(10);
  const auto original = p;
  std::vector<float> tau(10, 0.5f), tau9(9, 0.5f);
  const Pose ok = Pose::identity();
  const Pose zero{ref::quatFromWxyz(0.0, 0.0, 0.0, 0.0), glm::dvec3(0.0)};
  const Pose nanRot{ref::quatFromWxyz(1.0, nan, 0.0, 0.0), glm::dvec3(0.0)};
  const Pose nanT{ref::quatFromWxyz(1.0, 0.0, 0.0, 0.0), glm::dvec3(0.0, inf, 0.0)};
  const Pose hugeT{ref::quatFromWxyz(1.0, 0.0, 0.0, 0.0), glm::dvec3(1e39, 0.0, 0.0)};
  Engine& e = engine();

  expectInvalid([&] { e.transform(zero, p); }, "transform: the pose's rotation is zero");
  expectInvalid([&] { e.transform(nanRot, p); }, "transform: the pose's rotation has a non-finite");
  expectInvalid([&] { e.transform(nanT, p); },
                "transform: the pose's translation has a non-finite");
  expectInvalid([&] { e.transform(hugeT, p); }, "translation does not fit in float");
  expectInvalid([&] { e.transform(ok, ConstPointSpan(p), PointSpan(p9)); }, "has 10 elements but");
  expectInvalid([&] { e.transform(ok, ConstPointSpan(p), PointSpan(p4)); }, "different layouts");

  expectInvalid([&] { e.transformInterpolated(ok, ok, tau9, p); },
                "transformInterpolated: tau has 9 elements");
  expectInvalid([&] { e.transformInterpolated(zero, ok, tau, p); },
                "the start pose's rotation is zero");
  expectInvalid([&] { e.transformInterpolated(ok, nanRot, tau, p); },
                "the end pose's rotation has a non-finite");
  expectInvalid([&] { e.transformInterpolated(nanT, ok, tau, p); }, "the start pose's translation");
  expectInvalid([&] { e.transformInterpolated(ok, hugeT, tau, p); },
                "the end pose's translation does not fit");
  const Pose minusHuge{ok.rotation, glm::dvec3(-3e38, 0.0, 0.0)},
      plusHuge{ok.rotation, glm::dvec3(3e38, 0.0, 0.0)};
  expectInvalid([&] { e.transformInterpolated(minusHuge, plusHuge, tau, p); },
                "the difference of the translations does not fit in float");
  expectInvalid([&] { e.transformInterpolated(ok, ok, tau, ConstPointSpan(p), PointSpan(p4)); },
                "different layouts");
  // tau must not share memory with the output.
  std::vector<glm::vec3> shared(10, glm::vec3(0.25f));
  const std::span<const float> tauInOutput(&shared[0].x, 10);
  expectInvalid([&] { e.transformInterpolated(ok, ok, tauInOutput, shared); },
                "tau and the output");
  // Partial overlap of input and output.
  std::vector<glm::vec3> big(20, glm::vec3(1, 0, 0));
  expectInvalid(
      [&] {
        e.transform(ok, ConstPointSpan(std::span<const glm::vec3>(big).subspan(0, 10)),
                    PointSpan(std::span<glm::vec3>(big).subspan(5, 10)));
      },
      "overlap partially");
  // Nothing was touched by the rejected calls; N = 0 is fine.
  EXPECT_EQ(0, std::memcmp(p.data(), original.data(), p.size() * sizeof(p[0])));
  std::vector<glm::vec3> none;
  e.transform(ok, none);
  e.transformInterpolated(ok, ok, std::span<const float>(), none);
}

TEST_P(TransformArguments, MessagesSpeakOfTheCall) {
  std::vector<glm::vec3> p(3);
  std::vector<float> tau(3);
  try {
    engine().transformInterpolated(
        Pose::identity(), Pose{ref::quatFromWxyz(0.0, 0.0, 0.0, 0.0), glm::dvec3(0.0)}, tau, p);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()),
              "transformInterpolated: the end pose's rotation is zero (0, 0, 0, 0), which is no "
              "rotation");
  }
}

}  // namespace
}  // namespace vkrot::test
