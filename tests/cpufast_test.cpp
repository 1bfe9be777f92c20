// The CPU fast path (Backend::CpuFast, src/cpufast/) against the scalar float reference
// (Backend::Cpu) and the double-precision references of tests/support: every kernel, both point
// layouts, in place and out of place, odd sizes that leave partial vectors, seeded batches of
// 2^20 elements, non-finite elements; the same bits for every thread count, every position of an
// element in its vector and every SIMD target this CPU can run; and how Backend::Auto chooses.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <hwy/targets.h>

#include "cpufast/cpufast.hpp"
#include "support/checks.hpp"
#include "support/double_reference.hpp"
#include "support/random_data.hpp"
#include "vkrot/engine.hpp"

namespace vkrot::test {
namespace {

constexpr std::size_t kBatch = std::size_t(1) << 20;
// Sizes around every vector width (1, 4, 8, 16 floats) and the parallel threshold (64 K).
const std::vector<std::size_t> kSizes{0, 1, 3, 7, 15, 17, 255, 257, 65537};
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr double kPi = std::numbers::pi;

Engine makeEngine(Backend backend, unsigned threads = 0) {
  EngineOptions options;
  options.backend = backend;
  options.threads = threads;
  return Engine(options);
}
Engine& reference() {
  static Engine e = makeEngine(Backend::Cpu);
  return e;
}
Engine& fast() {
  static Engine e = makeEngine(Backend::CpuFast);
  return e;
}

glm::quat q(float w, float x, float y, float z) {
  return ref::quatFromWxyz(w, x, y, z);
}

// Equal bits, or both NaN (a NaN's sign and payload are not specified).
bool sameFloat(float a, float b) {
  return std::memcmp(&a, &b, sizeof a) == 0 || (std::isnan(a) && std::isnan(b));
}
template <class T>
std::size_t countDifferent(const std::vector<T>& a, const std::vector<T>& b) {
  static_assert(sizeof(T) % sizeof(float) == 0);
  std::size_t diff = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const auto* x = reinterpret_cast<const float*>(&a[i]);
    const auto* y = reinterpret_cast<const float*>(&b[i]);
    bool same = true;
    for (std::size_t k = 0; k < sizeof(T) / sizeof(float); ++k)
      same = same && sameFloat(x[k], y[k]);
    diff += !same;
  }
  return diff;
}

// Restores the real CPU's targets when a test that forced one ends.
struct ForcedTargets {
  ~ForcedTargets() { hwy::SetSupportedTargetsForTest(0); }
};

// ---------------------------------------------------------------- point kernels

enum class PointKernel { RotateUnit, RotateEach, Rodrigues, RodriguesEach };
const PointKernel kPointKernels[] = {PointKernel::RotateUnit, PointKernel::RotateEach,
                                     PointKernel::Rodrigues, PointKernel::RodriguesEach};

const char* name(PointKernel k) {
  switch (k) {
    case PointKernel::RotateUnit: return "rotate_quat";
    case PointKernel::RotateEach: return "rotate_quat_each";
    case PointKernel::Rodrigues: return "rotate_axis_angle";
    case PointKernel::RodriguesEach: return "rotate_axis_angle_each";
  }
  return "?";
}

template <class P>
std::string layoutName() {
  return sizeof(P) == 12 ? "PackedXyz" : "Xyzw";
}

// One point kernel with its inputs: the points and whatever parameters the kernel takes.
template <class P>
struct PointCase {
  PointKernel kernel = PointKernel::RotateUnit;
  std::vector<P> in;
  glm::quat rot{1, 0, 0, 0};    // RotateUnit (not unit length: rotation by rot/|rot|)
  std::vector<glm::quat> rots;  // RotateEach
  glm::dvec3 axis{0, 0, 1};     // Rodrigues
  double angle = 0;
  std::vector<glm::vec4> aa;  // RodriguesEach

  // The reference's float formulas give these kernels' very bits (see src/cpufast/cpufast.hpp);
  // RodriguesEach has its own sin and cos.
  bool bitExact() const { return kernel != PointKernel::RodriguesEach; }

  // Elements [offset, offset + src.size()) into dst; in place when src and dst are the same.
  void run(Engine& e, std::size_t offset, std::span<const P> src, std::span<P> dst) const {
    const std::size_t n = src.size();
    const bool inPlace =
        static_cast<const void*>(src.data()) == static_cast<const void*>(dst.data());
    const ConstPointSpan cin(src);
    const PointSpan out(dst);
    switch (kernel) {
      case PointKernel::RotateUnit: inPlace ? e.rotate(rot, out) : e.rotate(rot, cin, out); break;
      case PointKernel::RotateEach: {
        const auto r = std::span<const glm::quat>(rots).subspan(offset, n);
        inPlace ? e.rotate(r, out) : e.rotate(r, cin, out);
        break;
      }
      case PointKernel::Rodrigues:
        inPlace ? e.rotateAxisAngle(axis, angle, out) : e.rotateAxisAngle(axis, angle, cin, out);
        break;
      case PointKernel::RodriguesEach: {
        const auto a = std::span<const glm::vec4>(aa).subspan(offset, n);
        inPlace ? e.rotateAxisAngle(a, out) : e.rotateAxisAngle(a, cin, out);
        break;
      }
    }
  }
  std::vector<P> run(Engine& e) const {
    std::vector<P> out(in.size());
    run(e, 0, in, out);
    return out;
  }

  glm::dvec3 exact(std::size_t i) const {
    const glm::vec3 p = glm::vec3(xyz(in[i]));
    switch (kernel) {
      case PointKernel::RotateUnit: return rotateExact(rot, p);
      case PointKernel::RotateEach: return rotateExact(rots[i], p);
      case PointKernel::Rodrigues:
        return glm::length(axis) == 0 ? glm::dvec3(p) : rodriguesExact(axis, angle, p);
      case PointKernel::RodriguesEach: {
        const glm::dvec3 ax(aa[i].x, aa[i].y, aa[i].z);
        if (ax == glm::dvec3(0) && aa[i].w == 0) return glm::dvec3(p);
        return rodriguesExact(ax, aa[i].w, p);
      }
    }
    return {};
  }
};

// Random points (|p| log-uniform in [1e-3, 1e3]) and random parameters, including the extreme
// norms and tiny angles kernels_test uses.
template <class P>
PointCase<P> randomPointCase(PointKernel kernel, std::size_t n, std::uint64_t seed) {
  RandomData rnd(seed);
  PointCase<P> c;
  c.kernel = kernel;
  c.in = randomPoints<P>(rnd, n);
  c.rot = rnd.quat(0.1, 10);
  c.axis = rnd.direction() * 3.7;
  c.angle = rnd.uniform(-2 * kPi, 2 * kPi);
  if (kernel == PointKernel::RotateEach) {
    c.rots.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      c.rots[i] = i % 97 == 5   ? rnd.quat(1e-25, 1e-16)
                  : i % 97 == 6 ? rnd.quat(1e16, 1e25)
                                : rnd.quat(1e-3, 1e3);
    }
  }
  if (kernel == PointKernel::RodriguesEach) {
    c.aa.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const double len = i % 89 == 3 ? 1e-20 : i % 89 == 4 ? 1e20 : rnd.logUniform(1e-3, 1e3);
      const double a = i % 89 == 5 ? rnd.logUniform(1e-8, 1e-5) : rnd.uniform(-2 * kPi, 2 * kPi);
      c.aa[i] = glm::vec4(glm::vec3(rnd.direction() * len), float(a));
    }
  }
  return c;
}

// Runs the case on the fast path out of place and in place and on the reference; checks that in
// place == out of place, every point against the double reference and the float reference
// (bounds of checks.hpp), and the reference's bits where the kernel promises them.
template <class P>
void checkPointCase(const std::string& label, const PointCase<P>& c, bool report) {
  const std::vector<P> out = c.run(fast()), ref = c.run(reference());
  std::vector<P> inPlace = c.in;
  c.run(fast(), 0, inPlace, inPlace);
  EXPECT_EQ(countDifferent(inPlace, out), 0u) << label << ": in place differs from out of place";
  if (c.bitExact()) {
    EXPECT_EQ(countDifferent(out, ref), 0u) << label << ": not the reference's bits";
  }
  PointAccuracy acc{label};
  for (std::size_t i = 0; i < c.in.size(); ++i) acc.add(i, c.in[i], out[i], ref[i], c.exact(i));
  if (report) {
    acc.report();
  } else {
    EXPECT_EQ(acc.failures, 0u) << label;
  }
}

template <class P>
class CpuFastPoints : public ::testing::Test {};
using Layouts = ::testing::Types<glm::vec3, glm::vec4>;
class LayoutNames {
 public:
  template <class T>
  static std::string GetName(int) {
    return layoutName<T>();
  }
};
TYPED_TEST_SUITE(CpuFastPoints, Layouts, LayoutNames);

TYPED_TEST(CpuFastPoints, EveryKernelRandomBatch) {
  using P = TypeParam;
  for (PointKernel k : kPointKernels) {
    checkPointCase<P>(std::string("cpu-fast ") + name(k) + " " + layoutName<P>(),
                      randomPointCase<P>(k, kBatch, 1100 + int(k)), true);
  }
}

TYPED_TEST(CpuFastPoints, EveryKernelOddSizes) {
  using P = TypeParam;
  for (PointKernel k : kPointKernels) {
    for (std::size_t n : kSizes) {
      checkPointCase<P>(std::string(name(k)) + " N=" + std::to_string(n),
                        randomPointCase<P>(k, n, 1200 + n), false);
    }
  }
}

TYPED_TEST(CpuFastPoints, EdgeParameters) {
  using P = TypeParam;
  RandomData rnd(1300);
  std::vector<P> points = randomPoints<P>(rnd, 1000);
  for (const P& p : specialPoints<P>()) points.push_back(p);
  const float h = float(std::sqrt(0.5)), tiny = 0.5e-7f;
  for (const glm::quat& r :
       {q(1, 0, 0, 0), q(0, 1, 0, 0), q(0, 0, 0, 1), q(-1, 0, 0, 0), q(h, 0, 0, h),
        q(1, tiny, 0, 0), q(0.5e-20f, -0.5e-20f, 0.5e-20f, 0.5e-20f),
        q(3e20f, 1e20f, -2e20f, 0.5e20f)}) {
    PointCase<P> c;
    c.in = points;
    c.rot = r;
    checkPointCase<P>("rotate_quat edge quaternion", c, false);
  }
  const std::vector<std::pair<glm::dvec3, double>> axisAngles{
      {{0, 0, 1}, 0.0},        {{0, 0, 0}, 0.0},           {{1, 0, 0}, kPi},
      {{1, 2, 3}, 1e-7},       {{0, 0, 1}, -1e-7},         {{1e-30, 2e-30, 0}, 1.0},
      {{1e30, 0, 1e30}, -2.0}, {{0, 1, 0}, 20 * kPi + 0.3}};
  for (const auto& [axis, angle] : axisAngles) {
    PointCase<P> c;
    c.kernel = PointKernel::Rodrigues;
    c.in = points;
    c.axis = axis;
    c.angle = angle;
    checkPointCase<P>("rotate_axis_angle edge axis-angle", c, false);
  }
  // Per point: a pool of edge quaternions, and angles up to and beyond the vector sin/cos range
  // (|angle| > 1e5 rad takes the scalar path), zero axes with zero angles.
  PointCase<P> each, eachAa;
  each.kernel = PointKernel::RotateEach;
  eachAa.kernel = PointKernel::RodriguesEach;
  each.in = eachAa.in = points;
  const glm::quat pool[] = {q(1, 0, 0, 0),           q(0, 1, 0, 0),        q(-1, 0, 0, 0),
                            q(h, 0, 0, h),           q(1, 0.5e-7f, 0, 0),  q(2, 0, 0, 0),
                            q(1e-20f, 0, 1e-20f, 0), q(0, 3e20f, 0, 3e20f)};
  const float angles[] = {0.0f,      1e-7f,     -1e-7f, 3.14159265f, 1e3f,
                          -99999.0f, 100001.0f, 1e6f,   -3e7f,       1e30f};
  for (std::size_t i = 0; i < points.size(); ++i) {
    each.rots.push_back(pool[i % std::size(pool)]);
    const float a = angles[i % std::size(angles)];
    eachAa.aa.push_back(i % 13 == 0 ? glm::vec4(0, 0, 0, 0)
                                    : glm::vec4(glm::vec3(rnd.direction()), a));
  }
  checkPointCase<P>("rotate_quat_each edge quaternions", each, true);
  checkPointCase<P>("rotate_axis_angle_each edge and large angles", eachAa, true);
}

// Element k's result is non-finite, every other one finite and within the bounds.
template <class P>
void expectOnlyBadElement(const std::string& label, const PointCase<P>& c, std::size_t bad) {
  const std::vector<P> out = c.run(fast()), ref = c.run(reference());
  for (std::size_t i = 0; i < c.in.size(); ++i) {
    if (i == bad) {
      EXPECT_FALSE(allFinite(xyz(out[i]))) << label << ": the bad element's result is finite";
    } else {
      PointAccuracy acc{label};
      acc.add(i, c.in[i], out[i], ref[i], c.exact(i));
      EXPECT_EQ(acc.failures, 0u) << label << ": element " << i;
    }
  }
}

TYPED_TEST(CpuFastPoints, NonFiniteElements) {
  using P = TypeParam;
  // n = 37: index 3 sits inside a whole vector, 35 in the partial one at the end.
  for (std::size_t bad : {3u, 35u}) {
    for (PointKernel k : kPointKernels) {
      for (float v : {kNaN, kInf, -kInf}) {
        auto c = randomPointCase<P>(k, 37, 1400 + bad);
        c.in[bad].y = v;
        expectOnlyBadElement<P>(std::string(name(k)) + " non-finite point", c, bad);
      }
    }
    for (const glm::quat& r :
         {q(0, 0, 0, 0), q(kNaN, 0, 0, 0), q(1, kInf, 0, 0), q(1, 0, -kInf, kNaN)}) {
      auto c = randomPointCase<P>(PointKernel::RotateEach, 37, 1410 + bad);
      c.rots[bad] = r;
      expectOnlyBadElement<P>("rotate_quat_each degenerate quaternion", c, bad);
    }
    for (const glm::vec4& a :
         {glm::vec4(0, 0, 0, 1), glm::vec4(kNaN, 0, 1, 1), glm::vec4(0, 0, 1, kInf),
          glm::vec4(1, 0, 0, kNaN), glm::vec4(0, 1, 0, -kInf)}) {
      auto c = randomPointCase<P>(PointKernel::RodriguesEach, 37, 1420 + bad);
      c.aa[bad] = a;
      expectOnlyBadElement<P>("rotate_axis_angle_each degenerate axis-angle", c, bad);
    }
  }
}

TYPED_TEST(CpuFastPoints, SameBitsForEveryThreadCountAndPosition) {
  using P = TypeParam;
  // Large enough to be split over the threads (> 64 K), odd so the split leaves partial vectors.
  const std::size_t n = 300007;
  Engine one = makeEngine(Backend::CpuFast, 1), two = makeEngine(Backend::CpuFast, 2),
         three = makeEngine(Backend::CpuFast, 3);
  for (PointKernel k : kPointKernels) {
    const auto c = randomPointCase<P>(k, n, 1500 + int(k));
    const auto r1 = c.run(one);
    EXPECT_EQ(countDifferent(r1, c.run(two)), 0u) << name(k) << ": 1 vs 2 threads";
    EXPECT_EQ(countDifferent(r1, c.run(three)), 0u) << name(k) << ": 1 vs 3 threads";
    // The same elements starting 1, 2, 3, 5 places later: other positions within the vectors.
    for (std::size_t offset : {1u, 2u, 3u, 5u}) {
      const std::size_t m = 1000;
      std::vector<P> out(m);
      c.run(two, offset, std::span<const P>(c.in).subspan(offset, m), out);
      const std::vector<P> expected(r1.begin() + offset, r1.begin() + offset + m);
      EXPECT_EQ(countDifferent(out, expected), 0u) << name(k) << ": elements shifted by " << offset;
    }
  }
}

TYPED_TEST(CpuFastPoints, LargeOutOfPlaceGivesTheInPlaceBits) {
  // 24 MiB, split over the threads, out of place into outputs at two alignments.
  using P = TypeParam;
  const std::size_t n = (std::size_t(24) << 20) / sizeof(P) + 3;
  for (PointKernel k : {PointKernel::RotateUnit, PointKernel::RodriguesEach}) {
    const auto c = randomPointCase<P>(k, n, 1550 + int(k));
    std::vector<P> inPlace = c.in;
    c.run(fast(), 0, inPlace, inPlace);
    std::vector<P> buffer(n + 1);
    for (std::size_t offset : {0u, 1u}) {
      const std::span<P> out = std::span<P>(buffer).subspan(offset, n);
      c.run(fast(), 0, c.in, out);
      EXPECT_EQ(countDifferent(std::vector<P>(out.begin(), out.end()), inPlace), 0u)
          << name(k) << ": out of place at offset " << offset;
    }
  }
}

// ---------------------------------------------------------------- slerp

struct SlerpBatch {
  std::vector<glm::quat> q0, q1;
  std::vector<float> t;
  void add(const glm::quat& a, const glm::quat& b, float u) {
    q0.push_back(a);
    q1.push_back(b);
    t.push_back(u);
  }
};

// As kernels_test: 1 up to a quaternion-space angle of pi/2 on a direct path, 2 / sin(Omega)
// beyond.
double directConditioning(const glm::quat& q0, const glm::quat& q1) {
  const glm::dquat a = glm::normalize(toDouble(q0)), b = glm::normalize(toDouble(q1));
  const double dot = a.x * b.x + a.y * b.y + a.z * b.z + a.w * b.w;
  return dot >= 0 ? 1.0 : 2.0 / std::sqrt(std::max(1e-300, 1 - dot * dot));
}

void checkSlerpEach(const std::string& label, const SlerpBatch& b, SlerpPath path, bool report) {
  const std::size_t n = b.t.size();
  std::vector<glm::quat> out(n), ref(n), inPlace0 = b.q0, inPlace1 = b.q1;
  fast().slerp(b.q0, b.q1, b.t, out, path);
  reference().slerp(b.q0, b.q1, b.t, ref, path);
  fast().slerp(inPlace0, b.q1, b.t, inPlace0, path);
  fast().slerp(b.q0, inPlace1, b.t, inPlace1, path);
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

SlerpBatch randomSlerps(std::size_t n, std::uint64_t seed, SlerpPath path) {
  RandomData rnd(seed);
  SlerpBatch b;
  const double minDot = std::cos(0.75 * kPi);
  while (b.t.size() < n) {
    auto [a, c] = rnd.slerpPair(1e-7, path == SlerpPath::Shortest ? kPi : 2 * kPi);
    if (path == SlerpPath::Direct) {
      const double dot =
          double(a.x) * c.x + double(a.y) * c.y + double(a.z) * c.z + double(a.w) * c.w;
      if (dot < minDot) continue;  // kernels_test's limit for direct paths: 3pi/4
    }
    b.add(a, c, float(rnd.uniform(-0.5, 1.5)));
  }
  return b;
}

TEST(CpuFastSlerp, EachRandomShortest) {
  checkSlerpEach("cpu-fast slerp_each shortest, angles 1e-7..pi, t in [-0.5, 1.5]",
                 randomSlerps(kBatch, 1600, SlerpPath::Shortest), SlerpPath::Shortest, true);
}

TEST(CpuFastSlerp, EachRandomInterpolating) {
  // t in [0, 1]: here the rotation angle itself is held to 4e-7 rad too.
  RandomData rnd(1601);
  SlerpBatch b;
  for (std::size_t i = 0; i < kBatch; ++i) {
    auto [a, c] = rnd.slerpPair(1e-7, kPi);
    b.add(a, c, float(rnd.uniform(0, 1)));
  }
  checkSlerpEach("cpu-fast slerp_each shortest, t in [0, 1]", b, SlerpPath::Shortest, true);
}

TEST(CpuFastSlerp, EachRandomDirect) {
  checkSlerpEach("cpu-fast slerp_each direct, quaternion angles up to 3pi/4",
                 randomSlerps(kBatch, 1602, SlerpPath::Direct), SlerpPath::Direct, true);
}

TEST(CpuFastSlerp, EachOddSizes) {
  for (std::size_t n : kSizes) {
    checkSlerpEach("slerp_each N=" + std::to_string(n),
                   randomSlerps(n, 1603 + n, SlerpPath::Shortest), SlerpPath::Shortest, false);
  }
}

TEST(CpuFastSlerp, EachEdgeCases) {
  RandomData rnd(1604);
  SlerpBatch b;
  const float ts[] = {0.0f, 1.0f, -0.5f, 1.5f, 0.5f, 1e-7f, 1.0f - 6e-8f};
  for (int k = 0; k < 200; ++k) {
    const glm::quat a = rnd.unitQuat();
    const glm::quat neg = q(-a.w, -a.x, -a.y, -a.z);
    auto [n0, n1] = rnd.slerpPair(kPi - 1e-3, kPi - 1e-7);
    auto [s0, s1] = rnd.slerpPair(1e-7, 2e-7);
    const glm::quat small = q(a.w * 1e-3f, a.x * 1e-3f, a.y * 1e-3f, a.z * 1e-3f);
    const glm::quat big = q(a.w * 1e3f, a.x * 1e3f, a.y * 1e3f, a.z * 1e3f);
    const glm::quat huge = q(a.w * 1e25f, a.x * 1e25f, a.y * 1e25f, a.z * 1e25f);  // rescaled norms
    const glm::quat tiny = q(a.w * 1e-25f, a.x * 1e-25f, a.y * 1e-25f, a.z * 1e-25f);
    auto [r0, r1] = rnd.slerpPair(0.1, 3.0);
    for (float t : ts) {
      b.add(a, a, t);
      b.add(a, neg, t);
      b.add(n0, n1, t);
      b.add(s0, s1, t);
      b.add(small, r1, t);
      b.add(r0, big, t);
      b.add(huge, r1, t);
      b.add(r0, tiny, t);
    }
  }
  checkSlerpEach("cpu-fast slerp_each edge cases", b, SlerpPath::Shortest, true);
}

TEST(CpuFastSlerp, EachNonFiniteElements) {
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
  std::vector<glm::quat> out(b.t.size());
  for (SlerpPath path : {SlerpPath::Shortest, SlerpPath::Direct}) {
    fast().slerp(b.q0, b.q1, b.t, out, path);
    for (std::size_t i = 0; i < out.size(); ++i) {
      const bool finite = std::isfinite(out[i].x) && std::isfinite(out[i].y) &&
                          std::isfinite(out[i].z) && std::isfinite(out[i].w);
      EXPECT_EQ(finite, std::find(bad.begin(), bad.end(), i) == bad.end()) << "element " << i;
    }
  }
}

void checkSlerpArc(const std::string& label, const glm::quat& a, const glm::quat& b,
                   const std::vector<float>& t, SlerpPath path, bool report,
                   double vsReference = 0) {
  std::vector<glm::quat> out(t.size()), ref(t.size());
  fast().slerp(a, b, t, out, path);
  reference().slerp(a, b, t, ref, path);
  if (vsReference > 0) {  // far extrapolation: compared with the reference only
    double worst = 0;
    for (std::size_t i = 0; i < t.size(); ++i)
      worst = std::max(worst, rotationAngleBetween(toDouble(out[i]), toDouble(ref[i])) / 2);
    std::printf("[ measured ] %s: fast vs reference max %.3g rad\n", label.c_str(), worst);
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

TEST(CpuFastSlerp, ArcRandom) {
  RandomData rnd(1700);
  std::vector<float> t(kBatch);
  for (auto& u : t) u = float(rnd.uniform(-0.5, 1.5));
  for (double angle : {1e-7, 1e-4, 0.5, 2.0, kPi - 1e-6}) {
    auto [a, b] = rnd.slerpPair(angle, angle);
    checkSlerpArc("cpu-fast slerp_arc rotation angle " + std::to_string(angle), a, b, t,
                  SlerpPath::Shortest, true);
  }
  auto [a, b] = rnd.slerpPair(4.0, 4.0);
  checkSlerpArc("cpu-fast slerp_arc direct, rotation angle 4", a, b, t, SlerpPath::Direct, true);
}

TEST(CpuFastSlerp, ArcOddSizesAndEdges) {
  RandomData rnd(1701);
  for (std::size_t n : kSizes) {
    std::vector<float> t(n);
    for (auto& u : t) u = float(rnd.uniform(-0.5, 1.5));
    auto [a, b] = rnd.slerpPair(0.01, 3.0);
    checkSlerpArc("slerp_arc N=" + std::to_string(n), a, b, t, SlerpPath::Shortest, false);
  }
  const std::vector<float> t{0.0f, 1.0f, -0.5f, 1.5f, 0.25f, 1e-7f, 0.999999f};
  const glm::quat a = rnd.unitQuat();
  checkSlerpArc("slerp_arc identical", a, a, t, SlerpPath::Shortest, false);
  checkSlerpArc("slerp_arc antipodal", a, q(-a.w, -a.x, -a.y, -a.z), t, SlerpPath::Shortest, false);
  checkSlerpArc("slerp_arc non-unit", q(2, 0, 0, 0), q(0, 0, 0, 0.001f), t, SlerpPath::Shortest,
                false);
  // Far extrapolation: t Omega beyond 1e5 rad takes the scalar sin; the float arc's own error
  // (t times that of Omega) is the same for both, so the fast path is held to the reference.
  auto [c0, c1] = rnd.slerpPair(4.0, 4.0);
  checkSlerpArc("slerp_arc far extrapolation (scalar sin path)", c0, c1,
                {3e4f, -3e4f, 1e5f, 2.5e5f, -1e6f, 123456.7f}, SlerpPath::Direct, false, 1e-6);
  // NaN and infinite t give non-finite results, only there.
  std::vector<float> bad(20, 0.5f);
  bad[3] = kNaN;
  bad[17] = kInf;
  std::vector<glm::quat> out(bad.size());
  fast().slerp(a, c1, bad, out);
  for (std::size_t i = 0; i < out.size(); ++i)
    EXPECT_EQ(std::isfinite(out[i].w), i != 3 && i != 17) << i;
}

// ---------------------------------------------------------------- compose

void checkCompose(const std::string& label, const std::vector<glm::quat>& a,
                  const std::vector<glm::quat>& b, bool report) {
  const bool right = b.size() == 1 && a.size() != 1;
  std::vector<glm::quat> out(a.size()), ref(a.size());
  right ? fast().compose(a, b[0], out) : fast().compose(a, b, out);
  right ? reference().compose(a, b[0], ref) : reference().compose(a, b, ref);
  EXPECT_EQ(countDifferent(out, ref), 0u) << label << ": not the reference's bits";
  std::vector<glm::quat> inPlace = a;
  right ? fast().compose(inPlace, b[0], inPlace) : fast().compose(inPlace, b, inPlace);
  EXPECT_EQ(countDifferent(inPlace, out), 0u) << label << ": in place (out = a) differs";
  if (!right) {
    inPlace = b;
    fast().compose(a, inPlace, inPlace);
    EXPECT_EQ(countDifferent(inPlace, out), 0u) << label << ": in place (out = b) differs";
  }
  ErrorStats stats;
  std::size_t failures = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const glm::quat& bi = right ? b[0] : b[i];
    const glm::dquat exact = composeExact(a[i], bi);
    const glm::dquat r = toDouble(out[i]);
    const double e = std::max({std::abs(r.x - exact.x), std::abs(r.y - exact.y),
                               std::abs(r.z - exact.z), std::abs(r.w - exact.w)}) /
                     (glm::length(toDouble(a[i])) * glm::length(toDouble(bi)) * kEps);
    stats.add(e, i);
    if (!(e <= kComposeBoundEps) && failures++ < 5)
      ADD_FAILURE() << label << " element " << i << ": " << e << " eps|a||b|";
  }
  if (report)
    std::printf("[ measured ] %s: %s\n", label.c_str(), stats.summary("eps*|a||b|").c_str());
  EXPECT_EQ(failures, 0u) << label;
}

std::vector<glm::quat> randomQuats(RandomData& rnd, std::size_t n) {
  std::vector<glm::quat> v(n);
  for (auto& x : v) x = rnd.quat(1e-3, 1e3);
  return v;
}

TEST(CpuFastCompose, EachAndRightRandom) {
  RandomData rnd(1800);
  const auto a = randomQuats(rnd, kBatch), b = randomQuats(rnd, kBatch);
  checkCompose("cpu-fast compose_each", a, b, true);
  checkCompose("cpu-fast compose_right", a, {rnd.quat(0.5, 2)}, true);
}

TEST(CpuFastCompose, OddSizesAndNonFinite) {
  RandomData rnd(1801);
  for (std::size_t n : kSizes) {
    const auto a = randomQuats(rnd, n), b = randomQuats(rnd, n);
    checkCompose("compose_each N=" + std::to_string(n), a, b, false);
    checkCompose("compose_right N=" + std::to_string(n), a, {rnd.quat(0.5, 2)}, false);
  }
  auto a = randomQuats(rnd, 37), b = randomQuats(rnd, 37);
  a[3].y = kNaN;
  b[35].w = kInf;
  std::vector<glm::quat> out(a.size());
  fast().compose(a, b, out);
  for (std::size_t i = 0; i < out.size(); ++i) {
    const bool finite = std::isfinite(out[i].x) && std::isfinite(out[i].y) &&
                        std::isfinite(out[i].z) && std::isfinite(out[i].w);
    EXPECT_EQ(finite, i != 3 && i != 35) << i;
  }
}

TEST(CpuFastQuats, SameBitsForEveryThreadCount) {
  const std::size_t n = 200003;
  RandomData rnd(1900);
  const SlerpBatch s = randomSlerps(n, 1901, SlerpPath::Shortest);
  const auto a = randomQuats(rnd, n), b = randomQuats(rnd, n);
  auto all = [&](Engine& e) {
    std::vector<glm::quat> r(4 * n);
    const std::span<glm::quat> out(r);
    e.slerp(s.q0, s.q1, s.t, out.subspan(0, n));
    e.slerp(s.q0[0], s.q1[0], s.t, out.subspan(n, n));
    e.compose(a, b, out.subspan(2 * n, n));
    e.compose(a, b[0], out.subspan(3 * n, n));
    return r;
  };
  Engine one = makeEngine(Backend::CpuFast, 1), two = makeEngine(Backend::CpuFast, 2),
         three = makeEngine(Backend::CpuFast, 3);
  const auto r1 = all(one);
  EXPECT_EQ(countDifferent(r1, all(two)), 0u);
  EXPECT_EQ(countDifferent(r1, all(three)), 0u);
}

// ---------------------------------------------------------------- dispatch targets

// Every kernel on a mix of random, edge and non-finite inputs; the results concatenated.
std::vector<float> everyKernel(Engine& e) {
  const std::size_t n = 1003;  // whole vectors of every width and a partial one
  std::vector<float> all;
  auto append = [&](const auto& v) {
    const auto* f = reinterpret_cast<const float*>(v.data());
    all.insert(all.end(), f, f + v.size() * sizeof(v[0]) / sizeof(float));
  };
  auto points = [&]<class P>(P) {
    for (PointKernel k : kPointKernels) {
      auto c = randomPointCase<P>(k, n, 2000 + int(k));
      c.in[10].x = kNaN;
      c.in[11].z = kInf;
      if (k == PointKernel::RotateEach) c.rots[12] = q(0, 0, 0, 0);
      if (k == PointKernel::RodriguesEach) {
        c.aa[12] = glm::vec4(0, 0, 0, 0);
        c.aa[13] = glm::vec4(1, 2, 3, 3e5f);  // the scalar sin/cos path
        c.aa[14] = glm::vec4(0, 0, 1, kNaN);
      }
      append(c.run(e));
    }
  };
  points(glm::vec3());
  points(glm::vec4());
  SlerpBatch s = randomSlerps(n, 2010, SlerpPath::Shortest);
  s.t[20] = kNaN;
  s.q0[21] = q(0, 0, 0, 0);
  s.q1[22] = s.q0[22];
  s.t[23] = 5e5f;
  std::vector<glm::quat> out(n);
  for (SlerpPath path : {SlerpPath::Shortest, SlerpPath::Direct}) {
    e.slerp(s.q0, s.q1, s.t, out, path);
    append(out);
  }
  e.slerp(s.q0[0], s.q1[0], s.t, out);
  append(out);
  RandomData rnd(2011);
  const auto a = randomQuats(rnd, n), b = randomQuats(rnd, n);
  e.compose(a, b, out);
  append(out);
  e.compose(a, b[0], out);
  append(out);
  return all;
}

TEST(CpuFastDispatch, EveryTargetGivesTheSameBits) {
  ForcedTargets restore;
  const auto targets = hwy::SupportedAndGeneratedTargets();  // best first
  ASSERT_FALSE(targets.empty());
  std::printf("[ target   ] dispatching to %s (%s); this CPU runs:", cpufast::targetName(),
              cpufast::instructionSet());
  for (auto t : targets) std::printf(" %s", hwy::TargetName(t));
  std::printf("\n");
  std::optional<std::vector<float>> first;
  for (auto t : targets) {
    hwy::SetSupportedTargetsForTest(t);
    ASSERT_STREQ(cpufast::targetName(), hwy::TargetName(t)) << "could not force the target";
    const auto bits = everyKernel(fast());
    if (!first) {
      first = bits;
      continue;
    }
    std::size_t diff = 0;
    for (std::size_t i = 0; i < bits.size(); ++i) diff += !sameFloat(bits[i], (*first)[i]);
    EXPECT_EQ(diff, 0u) << hwy::TargetName(t) << " differs from "
                        << hwy::TargetName(targets.front()) << " in " << diff << " of "
                        << bits.size() << " floats";
    std::printf("[ target   ] %s: %zu floats, %zu differ from %s\n", hwy::TargetName(t),
                bits.size(), diff, hwy::TargetName(targets.front()));
  }
}

TEST(CpuFastDispatch, DescribeSaysTargetAndThreads) {
  Engine e = makeEngine(Backend::CpuFast, 3);
  EXPECT_EQ(e.backend(), Backend::CpuFast);
  EXPECT_EQ(e.device(), nullptr);
  EXPECT_EQ(e.describe(),
            std::string("CPU fast path (") + cpufast::instructionSet() + ", 3 threads)");
  EXPECT_EQ(makeEngine(Backend::CpuFast, 1).describe(),
            std::string("CPU fast path (") + cpufast::instructionSet() + ", 1 thread)");
  std::printf("[ target   ] %s\n", fast().describe().c_str());
  EXPECT_THROW(makeEngine(Backend::CpuFast, 100000), Error);
}

// ---------------------------------------------------------------- Backend::Auto

class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    value ? setenv(name, value, 1) : unsetenv(name);
  }
  ~ScopedEnv() { old_ ? setenv(name_, old_->c_str(), 1) : unsetenv(name_); }

 private:
  const char* name_;
  std::optional<std::string> old_;
};

TEST(CpuFastAuto, NamesAndDefault) {
  EXPECT_STREQ(toString(Backend::CpuFast), "cpu-fast");
  EXPECT_STREQ(toString(Backend::Auto), "auto");
  EXPECT_STREQ(toString(Backend::Vulkan), "vulkan");
  EXPECT_STREQ(toString(Backend::Cpu), "cpu");
  EXPECT_EQ(EngineOptions().backend, Backend::Auto);
  EXPECT_EQ(EngineOptions().threads, 0u);
  for (Backend b : {Backend::Vulkan, Backend::Cpu, Backend::CpuFast}) {
    EngineOptions o;
    o.backend = b;
    const auto choice = resolveBackend(o);
    EXPECT_EQ(choice.backend, b);
    EXPECT_EQ(choice.reason, "requested");
  }
}

TEST(CpuFastAuto, NoDriverMeansTheCpuFastPathSilently) {
  ScopedEnv env("VK_DRIVER_FILES", "/nonexistent");
  ScopedEnv env2("VK_ICD_FILENAMES", "/nonexistent");
  const auto choice = resolveBackend();
  EXPECT_EQ(choice.backend, Backend::CpuFast);
  EXPECT_EQ(choice.reason, "no Vulkan driver");
  Engine e;  // the default options: Auto
  EXPECT_EQ(e.backend(), Backend::CpuFast);
  EXPECT_EQ(e.describe(), fast().describe() + ": no Vulkan driver");
  std::vector<glm::vec3> p{{1, 0, 0}};
  e.rotateAxisAngle(glm::dvec3(0, 0, 1), kPi / 2, p);
  EXPECT_NEAR(p[0].y, 1.0f, 1e-6f);
}

TEST(CpuFastAuto, HardwareGpuOrTheCpuFastPath) {
  ScopedEnv env("VKROT_DEVICE", nullptr);
  std::vector<DeviceInfo> devices;
  try {
    devices = listDevices();
  } catch (const Error& e) {
    GTEST_SKIP() << "no Vulkan driver here (covered by NoDriverMeansTheCpuFastPathSilently): "
                 << e.what();
  }
  const DeviceInfo* chosen = nullptr;
  for (const auto& d : devices) chosen = d.chosen ? &d : chosen;
  const bool hardware =
      chosen && (chosen->type == "discrete GPU" || chosen->type == "integrated GPU" ||
                 chosen->type == "virtual GPU");
  const auto choice = resolveBackend();
  Engine e;
  std::printf("[ auto     ] %s\n", e.describe().c_str());
  EXPECT_EQ(e.backend(), choice.backend);
  if (hardware) {
    EXPECT_EQ(choice.backend, Backend::Vulkan);
    EXPECT_EQ(choice.reason, "hardware GPU: " + chosen->name + " (" + chosen->type + ")");
    ASSERT_NE(e.device(), nullptr);
    EXPECT_EQ(e.device()->name, chosen->name);
  } else {
    EXPECT_EQ(choice.backend, Backend::CpuFast);
    if (chosen && chosen->name.find("llvmpipe") != std::string::npos) {
      EXPECT_EQ(choice.reason, "no hardware GPU; lavapipe is slower");
      EXPECT_EQ(e.describe(), fast().describe() + ": no hardware GPU; lavapipe is slower");
    }
  }
  // Naming a device means that device, through Vulkan, whatever its type.
  if (chosen) {
    EngineOptions o;
    o.device = std::to_string(chosen->index);
    const auto named = resolveBackend(o);
    EXPECT_EQ(named.backend, Backend::Vulkan);
    EXPECT_EQ(named.reason, "device '" + o.device + "' selected by EngineOptions::device");
    Engine byName(o);
    ASSERT_NE(byName.device(), nullptr);
    EXPECT_EQ(byName.device()->name, chosen->name);
    ScopedEnv pick("VKROT_DEVICE", o.device.c_str());
    EXPECT_EQ(resolveBackend().reason, "device '" + o.device + "' selected by VKROT_DEVICE");
  }
}

}  // namespace
}  // namespace vkrot::test
