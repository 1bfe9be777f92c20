// Every kernel on the Vulkan device against the float CPU reference and a double-precision
// reference: seeded random batches of >= 1 M elements, and the edge cases of DESIGN.md.
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "engine/engine_access.hpp"
#include "support/checks.hpp"
#include "support/double_reference.hpp"
#include "support/gpu_environment.hpp"
#include "support/random_data.hpp"
#include "vkrot/engine.hpp"

namespace vkrot::test {
namespace {

constexpr std::size_t kBatch = std::size_t(1) << 20;  // elements per random batch
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr double kPi = std::numbers::pi;

Engine& cpuEngine() {
  static Engine engine = [] {
    EngineOptions options;
    options.backend = Backend::Cpu;
    return Engine(options);
  }();
  return engine;
}

glm::quat q(float w, float x, float y, float z) { return ref::quatFromWxyz(w, x, y, z); }

// Edge cases and random points, special ones first, in a batch that is not a whole number of
// the CPU-device kernels' blocks: the tuned kernel takes the special points, the plain one the
// last few (small calls run the plain kernel alone; see kPlainBelow in src/gpu/runtime.cpp).
constexpr std::size_t kEdgeBatch = 3003;

template <class P>
std::vector<P> withSpecialPointsFirst(RandomData& rnd, std::size_t n) {
  auto points = specialPoints<P>();
  for (const auto& p : randomPoints<P>(rnd, n - points.size())) points.push_back(p);
  return points;
}

template <class P>
class PointKernels : public GpuTest {};
using Layouts = ::testing::Types<glm::vec3, glm::vec4>;
class LayoutNames {
 public:
  template <class T>
  static std::string GetName(int) {
    return sizeof(T) == 12 ? "PackedXyz" : "Xyzw";
  }
};
TYPED_TEST_SUITE(PointKernels, Layouts, LayoutNames);

// Runs a point kernel out of place and in place on the device and on the CPU backend, checks
// in place == out of place, and compares every point with `exact(i)`.
template <class P, class Run, class Exact>
void checkPointKernel(const std::string& label, const std::vector<P>& in, Run&& run, Exact&& exact,
                      bool report = true) {
  std::vector<P> dev(in.size()), cpu(in.size()), inPlace = in;
  run(GpuEnvironment::engine(), std::span<const P>(in), std::span<P>(dev));
  run(&cpuEngine(), std::span<const P>(in), std::span<P>(cpu));
  run(GpuEnvironment::engine(), std::span<const P>(inPlace), std::span<P>(inPlace));
  // memcmp's pointers must not be null even for 0 bytes (UBSan): skip empty inputs.
  ASSERT_TRUE(in.empty() || std::memcmp(inPlace.data(), dev.data(), dev.size() * sizeof(P)) == 0)
      << label << ": in-place result differs from out-of-place";
  PointAccuracy acc{label};
  for (std::size_t i = 0; i < in.size(); ++i) acc.add(i, in[i], dev[i], cpu[i], exact(i));
  if (report) {
    acc.report();
  } else {
    EXPECT_EQ(acc.failures, 0u) << label;
  }
}

// Element k of `in` is non-finite; its result must be non-finite, all others within bounds.
template <class P, class Run, class Exact>
void checkNonFiniteElement(const std::string& label, std::vector<P> in, std::size_t k, Run&& run,
                           Exact&& exact) {
  std::vector<P> dev(in.size()), cpu(in.size());
  run(GpuEnvironment::engine(), std::span<const P>(in), std::span<P>(dev));
  run(&cpuEngine(), std::span<const P>(in), std::span<P>(cpu));
  for (std::size_t i = 0; i < in.size(); ++i) {
    if (i == k) {
      EXPECT_FALSE(allFinite(xyz(dev[i]))) << label << ": device result of the bad element is finite";
      EXPECT_FALSE(allFinite(xyz(cpu[i]))) << label << ": CPU result of the bad element is finite";
    } else {
      PointAccuracy acc{label};
      acc.add(i, in[i], dev[i], cpu[i], exact(i));
      EXPECT_EQ(acc.failures, 0u) << label << ": element " << i << " next to the bad one";
    }
  }
}

// ---------------------------------------------------------------- which kernels are under test

class KernelVariants : public GpuTest {};

TEST_F(KernelVariants, AreTheOnesThisRunIsFor) {
  // This binary runs once per device path (tests/CMakeLists.txt); make sure each run really
  // exercises the kernels it is meant to: the device-tuned variants of the rotate kernels on a
  // CPU device, the plain ones when forced.
  auto* runtime = EngineAccess::runtime(gpu());
  ASSERT_NE(runtime, nullptr);
  std::vector<glm::vec4> points(kBatch, glm::vec4(1, 2, 3, 4));
  gpu().rotate(q(1, 0, 0, 0), points);
  const std::string variant = runtime->lastCall().variant;
  std::printf("[ variant  ] rotate_quat ran as %s (%s)\n", variant.c_str(), GpuEnvironment::paths().c_str());
  const bool tuned = runtime->deviceClass() == gpu::DeviceClass::Cpu;
  EXPECT_EQ(variant, tuned ? "rotate_quat_cpu" : "rotate_quat");
  if (GpuEnvironment::options().forcePlainKernels) {
    EXPECT_FALSE(tuned);
  }
  EXPECT_EQ(runtime->lastCall().staged, GpuEnvironment::options().forceStaging ||
                                            runtime->context().properties().deviceType ==
                                                vk::PhysicalDeviceType::eDiscreteGpu);
}

// ---------------------------------------------------------------- rotate by one quaternion

template <class P>
auto rotateUniform(const glm::quat& rot) {
  return [rot](Engine* e, std::span<const P> in, std::span<P> out) {
    if (in.data() == out.data()) {
      e->rotate(rot, PointSpan(out));
    } else {
      e->rotate(rot, ConstPointSpan(in), PointSpan(out));
    }
  };
}

TYPED_TEST(PointKernels, RotateUniformRandom) {
  using P = TypeParam;
  RandomData rnd(101);
  const auto in = randomPoints<P>(rnd, kBatch);
  const glm::quat rot = rnd.quat(0.1, 10);  // not unit: rotation by q/|q|
  checkPointKernel<P>("rotate_quat " + LayoutNames::GetName<P>(0), in, rotateUniform<P>(rot),
                      [&](std::size_t i) { return rotateExact(rot, glm::vec3(xyz(in[i]))); });
}

TYPED_TEST(PointKernels, RotateUniformEdgeQuaternions) {
  using P = TypeParam;
  RandomData rnd(102);
  auto in = withSpecialPointsFirst<P>(rnd, kEdgeBatch);
  const float h = float(std::sqrt(0.5));
  const float tiny = 0.5e-7f;  // quaternion of a 1e-7 rad rotation: sin(0.5e-7)
  const std::vector<std::pair<const char*, glm::quat>> cases{
      {"identity", q(1, 0, 0, 0)},
      {"180 about x", q(0, 1, 0, 0)},
      {"180 about y", q(0, 0, 1, 0)},
      {"180 about z", q(0, 0, 0, 1)},
      {"-identity", q(-1, 0, 0, 0)},
      {"90 about z", q(h, 0, 0, h)},
      {"1e-7 rad about x", q(1, tiny, 0, 0)},
      {"1e-7 rad about (1,1,1)", q(1, tiny / 1.7320508f, tiny / 1.7320508f, tiny / 1.7320508f)},
      {"norm 1e-20", q(0.5e-20f, -0.5e-20f, 0.5e-20f, 0.5e-20f)},
      {"norm 1e20", q(3e20f, 1e20f, -2e20f, 0.5e20f)},
      {"norm 1e-3", q(1e-3f, 2e-3f, 0, -1e-3f)},
  };
  for (const auto& [name, rot] : cases) {
    checkPointKernel<P>(std::string("rotate_quat ") + name, in, rotateUniform<P>(rot),
                        [&](std::size_t i) { return rotateExact(rot, glm::vec3(xyz(in[i]))); },
                        false);
  }
  // The identity leaves every point unchanged (exactly; -0 may come back as +0).
  std::vector<P> out(in.size());
  this->gpu().rotate(q(1, 0, 0, 0), ConstPointSpan(std::span<const P>(in)), PointSpan(std::span<P>(out)));
  for (std::size_t i = 0; i < in.size(); ++i) EXPECT_TRUE(in[i] == out[i]) << "identity changed point " << i;
}

TYPED_TEST(PointKernels, RotateUniformNonFiniteElement) {
  using P = TypeParam;
  RandomData rnd(103);
  const glm::quat rot = rnd.unitQuat();
  for (float bad : {kNaN, kInf, -kInf}) {
    auto in = randomPoints<P>(rnd, kEdgeBatch);
    in[150].y = bad;
    checkNonFiniteElement<P>("rotate_quat non-finite point", in, 150, rotateUniform<P>(rot),
                             [&](std::size_t i) { return rotateExact(rot, glm::vec3(xyz(in[i]))); });
  }
}

TYPED_TEST(PointKernels, RotateUniformSizes) {
  using P = TypeParam;
  RandomData rnd(104);
  const glm::quat rot = rnd.unitQuat();
  for (std::size_t n : {0u, 1u, 63u, 64u, 65u, 255u, 256u, 257u, 2047u, 2048u, 2051u, 2056u, 2057u, 4101u}) {
    const auto in = randomPoints<P>(rnd, n);
    checkPointKernel<P>("rotate_quat N=" + std::to_string(n), in, rotateUniform<P>(rot),
                        [&](std::size_t i) { return rotateExact(rot, glm::vec3(xyz(in[i]))); },
                        false);
  }
}

// ---------------------------------------------------------------- one quaternion per point

template <class P>
auto rotateEach(const std::vector<glm::quat>& rots) {
  return [&rots](Engine* e, std::span<const P> in, std::span<P> out) {
    if (in.data() == out.data()) {
      e->rotate(std::span<const glm::quat>(rots), PointSpan(out));
    } else {
      e->rotate(std::span<const glm::quat>(rots), ConstPointSpan(in), PointSpan(out));
    }
  };
}

TYPED_TEST(PointKernels, RotateEachRandom) {
  using P = TypeParam;
  RandomData rnd(201);
  const auto in = randomPoints<P>(rnd, kBatch);
  std::vector<glm::quat> rots(kBatch);
  for (auto& r : rots) r = rnd.quat(1e-3, 1e3);
  // Extreme norms take the rescaling path of quat_safe_scale.
  for (std::size_t i = 0; i < 1000; ++i) rots[i] = rnd.quat(1e-25, 1e-16);
  for (std::size_t i = 1000; i < 2000; ++i) rots[i] = rnd.quat(1e16, 1e25);
  checkPointKernel<P>("rotate_quat_each " + LayoutNames::GetName<P>(0), in, rotateEach<P>(rots),
                      [&](std::size_t i) { return rotateExact(rots[i], glm::vec3(xyz(in[i]))); });
}

TYPED_TEST(PointKernels, RotateEachEdgeCases) {
  using P = TypeParam;
  RandomData rnd(202);
  auto in = withSpecialPointsFirst<P>(rnd, kEdgeBatch);
  const float h = float(std::sqrt(0.5));
  const glm::quat pool[] = {q(1, 0, 0, 0), q(0, 1, 0, 0), q(0, 0, 1, 0), q(0, 0, 0, 1),
                            q(-1, 0, 0, 0), q(h, 0, 0, h), q(1, 0.5e-7f, 0, 0),
                            q(2, 0, 0, 0), q(1e-20f, 0, 1e-20f, 0), q(0, 3e20f, 0, 3e20f)};
  std::vector<glm::quat> rots(in.size());
  for (std::size_t i = 0; i < rots.size(); ++i) rots[i] = pool[i % std::size(pool)];
  checkPointKernel<P>("rotate_quat_each edge quaternions", in, rotateEach<P>(rots),
                      [&](std::size_t i) { return rotateExact(rots[i], glm::vec3(xyz(in[i]))); });
}

TYPED_TEST(PointKernels, RotateEachDegenerateElement) {
  using P = TypeParam;
  RandomData rnd(203);
  const auto in = randomPoints<P>(rnd, kEdgeBatch);
  for (const glm::quat bad : {q(0, 0, 0, 0), q(kNaN, 0, 0, 0), q(1, kInf, 0, 0), q(1, 0, -kInf, kNaN)}) {
    std::vector<glm::quat> rots(in.size());
    for (auto& r : rots) r = rnd.unitQuat();
    rots[77] = bad;
    checkNonFiniteElement<P>("rotate_quat_each degenerate quaternion", in, 77, rotateEach<P>(rots),
                             [&](std::size_t i) { return rotateExact(rots[i], glm::vec3(xyz(in[i]))); });
  }
}

// ---------------------------------------------------------------- Rodrigues, one axis-angle

template <class P>
auto rodriguesUniform(const glm::dvec3& axis, double angle) {
  return [axis, angle](Engine* e, std::span<const P> in, std::span<P> out) {
    if (in.data() == out.data()) {
      e->rotateAxisAngle(axis, angle, PointSpan(out));
    } else {
      e->rotateAxisAngle(axis, angle, ConstPointSpan(in), PointSpan(out));
    }
  };
}

TYPED_TEST(PointKernels, RodriguesUniformRandom) {
  using P = TypeParam;
  RandomData rnd(301);
  const auto in = randomPoints<P>(rnd, kBatch);
  const glm::dvec3 axis = rnd.direction() * 3.7;
  const double angle = rnd.uniform(-2 * kPi, 2 * kPi);
  checkPointKernel<P>("rotate_axis_angle " + LayoutNames::GetName<P>(0), in,
                      rodriguesUniform<P>(axis, angle),
                      [&](std::size_t i) { return rodriguesExact(axis, angle, glm::vec3(xyz(in[i]))); });
}

TYPED_TEST(PointKernels, RodriguesUniformEdgeCases) {
  using P = TypeParam;
  RandomData rnd(302);
  auto in = withSpecialPointsFirst<P>(rnd, kEdgeBatch);
  const std::vector<std::tuple<const char*, glm::dvec3, double>> cases{
      {"zero angle", {0, 0, 1}, 0.0},
      {"zero axis, zero angle", {0, 0, 0}, 0.0},
      {"180 about x", {1, 0, 0}, kPi},
      {"180 about y", {0, 1, 0}, kPi},
      {"180 about z", {0, 0, 1}, kPi},
      {"1e-7 rad", {1, 2, 3}, 1e-7},
      {"-1e-7 rad", {0, 0, 1}, -1e-7},
      {"tiny axis", {1e-30, 2e-30, 0}, 1.0},
      {"huge axis", {1e30, 0, 1e30}, -2.0},
      {"several turns", {0, 1, 0}, 20 * kPi + 0.3},
  };
  for (const auto& [name, axis, angle] : cases) {
    checkPointKernel<P>(std::string("rotate_axis_angle ") + name, in, rodriguesUniform<P>(axis, angle),
                        [&](std::size_t i) {
                          return glm::length(axis) == 0 ? xyz(in[i])
                                                        : rodriguesExact(axis, angle, glm::vec3(xyz(in[i])));
                        },
                        false);
  }
}

TYPED_TEST(PointKernels, RodriguesUniformNonFiniteElement) {
  using P = TypeParam;
  RandomData rnd(303);
  const glm::dvec3 axis = rnd.direction();
  auto in = randomPoints<P>(rnd, kEdgeBatch);
  in[0].x = kNaN;
  checkNonFiniteElement<P>("rotate_axis_angle non-finite point", in, 0, rodriguesUniform<P>(axis, 1.0),
                           [&](std::size_t i) { return rodriguesExact(axis, 1.0, glm::vec3(xyz(in[i]))); });
}

// ---------------------------------------------------------------- Rodrigues per point

template <class P>
auto rodriguesEach(const std::vector<glm::vec4>& aa) {
  return [&aa](Engine* e, std::span<const P> in, std::span<P> out) {
    if (in.data() == out.data()) {
      e->rotateAxisAngle(std::span<const glm::vec4>(aa), PointSpan(out));
    } else {
      e->rotateAxisAngle(std::span<const glm::vec4>(aa), ConstPointSpan(in), PointSpan(out));
    }
  };
}

glm::dvec3 rodriguesEachExact(const glm::vec4& aa, const glm::vec3& p) {
  const glm::dvec3 axis(aa.x, aa.y, aa.z);
  if (axis == glm::dvec3(0) && aa.w == 0) return glm::dvec3(p);
  return rodriguesExact(axis, aa.w, p);
}

TYPED_TEST(PointKernels, RodriguesEachRandom) {
  using P = TypeParam;
  RandomData rnd(401);
  const auto in = randomPoints<P>(rnd, kBatch);
  std::vector<glm::vec4> aa(kBatch);
  for (auto& a : aa) a = glm::vec4(glm::vec3(rnd.direction() * rnd.logUniform(1e-3, 1e3)), float(rnd.uniform(-2 * kPi, 2 * kPi)));
  for (std::size_t i = 0; i < 1000; ++i) aa[i] = glm::vec4(glm::vec3(rnd.direction() * 1e-20), 1.5f);
  for (std::size_t i = 1000; i < 2000; ++i) aa[i] = glm::vec4(glm::vec3(rnd.direction() * 1e20), -0.5f);
  for (std::size_t i = 2000; i < 3000; ++i) aa[i] = glm::vec4(glm::vec3(rnd.direction()), float(rnd.logUniform(1e-8, 1e-5)));
  checkPointKernel<P>("rotate_axis_angle_each " + LayoutNames::GetName<P>(0), in, rodriguesEach<P>(aa),
                      [&](std::size_t i) { return rodriguesEachExact(aa[i], glm::vec3(xyz(in[i]))); });
}

TYPED_TEST(PointKernels, RodriguesEachDegenerateElement) {
  using P = TypeParam;
  RandomData rnd(402);
  const auto in = randomPoints<P>(rnd, kEdgeBatch);
  std::vector<glm::vec4> aa(in.size());
  for (auto& a : aa) a = glm::vec4(glm::vec3(rnd.direction()), float(rnd.uniform(-3, 3)));
  aa[10] = glm::vec4(0, 0, 0, 0);  // zero axis, zero angle: unchanged (and checked as such)
  for (const glm::vec4 bad : {glm::vec4(0, 0, 0, 1), glm::vec4(kNaN, 0, 1, 1), glm::vec4(0, 0, 1, kInf),
                              glm::vec4(1, 0, 0, kNaN)}) {
    aa[20] = bad;
    checkNonFiniteElement<P>("rotate_axis_angle_each degenerate axis-angle", in, 20, rodriguesEach<P>(aa),
                             [&](std::size_t i) { return rodriguesEachExact(aa[i], glm::vec3(xyz(in[i]))); });
  }
}

// ---------------------------------------------------------------- slerp, element-wise

class SlerpKernels : public GpuTest {};

struct SlerpBatch {
  std::vector<glm::quat> q0, q1;
  std::vector<float> t;
  void add(const glm::quat& a, const glm::quat& b, float u) {
    q0.push_back(a);
    q1.push_back(b);
    t.push_back(u);
  }
};

// Bound factor for a direct path: 1 up to a quaternion-space angle Omega of pi/2, 2 / sin(Omega)
// beyond (the result is then a difference of weights as large as 1/sin(Omega), and extrapolated
// t doubles that).
double directConditioning(const glm::quat& q0, const glm::quat& q1) {
  const glm::dquat a = glm::normalize(toDouble(q0)), b = glm::normalize(toDouble(q1));
  const double dot = a.x * b.x + a.y * b.y + a.z * b.z + a.w * b.w;
  return dot >= 0 ? 1.0 : 2.0 / std::sqrt(std::max(1e-300, 1 - dot * dot));
}

void checkSlerpEach(const std::string& label, const SlerpBatch& b, SlerpPath path) {
  const std::size_t n = b.t.size();
  std::vector<glm::quat> dev(n), cpu(n), inPlace = b.q0;
  GpuEnvironment::engine()->slerp(b.q0, b.q1, b.t, dev, path);
  cpuEngine().slerp(b.q0, b.q1, b.t, cpu, path);
  GpuEnvironment::engine()->slerp(inPlace, b.q1, b.t, inPlace, path);
  ASSERT_EQ(0, std::memcmp(inPlace.data(), dev.data(), n * sizeof(glm::quat))) << label << ": in place differs";
  SlerpAccuracy acc{label};
  for (std::size_t i = 0; i < n; ++i) {
    acc.add(i, dev[i], cpu[i], slerpExact(b.q0[i], b.q1[i], b.t[i], path == SlerpPath::Shortest),
            b.t[i], path == SlerpPath::Shortest ? 1.0 : directConditioning(b.q0[i], b.q1[i]));
  }
  acc.report();
}

TEST_F(SlerpKernels, EachRandomShortest) {
  RandomData rnd(501);
  SlerpBatch b;
  for (std::size_t i = 0; i < kBatch; ++i) {
    auto [a, c] = rnd.slerpPair(1e-7, kPi);
    b.add(a, c, float(rnd.uniform(-0.5, 1.5)));
  }
  checkSlerpEach("slerp_each shortest, angles 1e-7..pi, t in [-0.5, 1.5]", b, SlerpPath::Shortest);
}

TEST_F(SlerpKernels, EachRandomDirect) {
  // Direct paths up to a quaternion-space angle of 3pi/4. Towards pi the great circle through
  // q0 and q1 is ever less determined by float inputs (any float formula's error grows like
  // eps / sin(Omega), and at pi the circle is not unique), so the bound is asserted up to 3pi/4.
  RandomData rnd(502);
  SlerpBatch b;
  const double minDot = std::cos(0.75 * kPi);
  while (b.t.size() < kBatch) {
    auto [a, c] = rnd.slerpPair(1e-7, 2 * kPi);
    const double dot = double(a.x) * c.x + double(a.y) * c.y + double(a.z) * c.z + double(a.w) * c.w;
    if (dot < minDot) continue;
    b.add(a, c, float(rnd.uniform(-0.5, 1.5)));
  }
  checkSlerpEach("slerp_each direct, quaternion angles up to 3pi/4", b, SlerpPath::Direct);
}

TEST_F(SlerpKernels, EachEdgeCases) {
  RandomData rnd(503);
  SlerpBatch b;
  const float ts[] = {0.0f, 1.0f, -0.5f, 1.5f, 0.5f, 1e-7f, 1.0f - 6e-8f};
  for (int k = 0; k < 200; ++k) {
    const glm::quat a = rnd.unitQuat();
    const glm::quat neg = q(-a.w, -a.x, -a.y, -a.z);
    auto [n0, n1] = rnd.slerpPair(kPi - 1e-3, kPi - 1e-7);  // near 180° apart as rotations
    auto [s0, s1] = rnd.slerpPair(1e-7, 2e-7);               // tiny angles
    const glm::quat scaled = q(a.w * 1e-3f, a.x * 1e-3f, a.y * 1e-3f, a.z * 1e-3f);
    const glm::quat big = q(a.w * 1e3f, a.x * 1e3f, a.y * 1e3f, a.z * 1e3f);
    auto [r0, r1] = rnd.slerpPair(0.1, 3.0);
    for (float t : ts) {
      b.add(a, a, t);            // identical
      b.add(a, neg, t);          // antipodal: the same rotation
      b.add(n0, n1, t);          // near-antipodal rotations (dot ~ 0)
      b.add(s0, s1, t);
      b.add(scaled, r1, t);      // non-unit inputs
      b.add(r0, big, t);
    }
  }
  checkSlerpEach("slerp_each edge cases", b, SlerpPath::Shortest);
}

TEST_F(SlerpKernels, EachEndpointsAreExact) {
  // t = 0 gives q0 and t = 1 gives q1 (flipped for the shortest path), within the bounds.
  RandomData rnd(504);
  SlerpBatch b;
  for (int k = 0; k < 1000; ++k) {
    auto [a, c] = rnd.slerpPair(1e-3, 3.0);
    b.add(a, c, 0.0f);
    b.add(a, c, 1.0f);
  }
  std::vector<glm::quat> dev(b.t.size());
  gpu().slerp(b.q0, b.q1, b.t, dev);
  for (std::size_t i = 0; i < dev.size(); ++i) {
    const glm::quat& want = b.t[i] == 0 ? b.q0[i] : b.q1[i];
    EXPECT_LE(rotationAngleBetween(toDouble(dev[i]), toDouble(want)), kSlerpAngleBound) << i;
  }
}

TEST_F(SlerpKernels, EachNonFiniteElement) {
  RandomData rnd(505);
  SlerpBatch b;
  for (int k = 0; k < 100; ++k) {
    auto [a, c] = rnd.slerpPair(1e-3, 3.0);
    b.add(a, c, float(rnd.uniform(0, 1)));
  }
  b.t[5] = kNaN;
  b.t[6] = kInf;
  b.q0[7].x = kNaN;
  b.q1[8].w = -kInf;
  b.q0[9] = q(0, 0, 0, 0);
  std::vector<glm::quat> dev(b.t.size()), cpu(b.t.size());
  gpu().slerp(b.q0, b.q1, b.t, dev);
  cpuEngine().slerp(b.q0, b.q1, b.t, cpu);
  for (std::size_t i = 0; i < dev.size(); ++i) {
    const bool bad = i >= 5 && i <= 9;
    for (const glm::quat& r : {dev[i], cpu[i]}) {
      const bool finite = std::isfinite(r.x) && std::isfinite(r.y) && std::isfinite(r.z) && std::isfinite(r.w);
      EXPECT_EQ(finite, !bad) << "element " << i;
    }
  }
}

// ---------------------------------------------------------------- slerp along one arc

void checkSlerpArc(const std::string& label, const glm::quat& a, const glm::quat& b,
                   const std::vector<float>& t, SlerpPath path) {
  std::vector<glm::quat> dev(t.size()), cpu(t.size());
  GpuEnvironment::engine()->slerp(a, b, t, dev, path);
  cpuEngine().slerp(a, b, t, cpu, path);
  SlerpAccuracy acc{label};
  for (std::size_t i = 0; i < t.size(); ++i) {
    acc.add(i, dev[i], cpu[i], slerpExact(a, b, t[i], path == SlerpPath::Shortest), t[i],
            path == SlerpPath::Shortest ? 1.0 : directConditioning(a, b));
  }
  acc.report();
}

TEST_F(SlerpKernels, ArcRandom) {
  RandomData rnd(601);
  std::vector<float> t(kBatch);
  for (auto& u : t) u = float(rnd.uniform(-0.5, 1.5));
  for (double angle : {1e-7, 1e-4, 0.5, 2.0, kPi - 1e-6}) {
    auto [a, b] = rnd.slerpPair(angle, angle);
    checkSlerpArc("slerp_arc rotation angle " + std::to_string(angle), a, b, t, SlerpPath::Shortest);
  }
  auto [a, b] = rnd.slerpPair(4.0, 4.0);
  checkSlerpArc("slerp_arc direct, rotation angle 4", a, b, t, SlerpPath::Direct);
}

TEST_F(SlerpKernels, ArcEdgeCases) {
  RandomData rnd(602);
  const std::vector<float> t{0.0f, 1.0f, -0.5f, 1.5f, 0.25f, kNaN};
  const glm::quat a = rnd.unitQuat();
  const std::vector<float> finiteT(t.begin(), t.end() - 1);
  checkSlerpArc("slerp_arc identical", a, a, finiteT, SlerpPath::Shortest);
  checkSlerpArc("slerp_arc antipodal", a, q(-a.w, -a.x, -a.y, -a.z), finiteT, SlerpPath::Shortest);
  checkSlerpArc("slerp_arc non-unit", q(2, 0, 0, 0), q(0, 0, 0, 0.001f), finiteT, SlerpPath::Shortest);
  std::vector<glm::quat> out(t.size());
  gpu().slerp(a, a, t, out);
  EXPECT_TRUE(std::isnan(out.back().w)) << "NaN t must give a NaN result";
  for (std::size_t i = 0; i + 1 < out.size(); ++i) EXPECT_TRUE(std::isfinite(out[i].w)) << i;
}

// ---------------------------------------------------------------- compose

class ComposeKernels : public GpuTest {};

void checkCompose(const std::string& label, const std::vector<glm::quat>& a,
                  const std::vector<glm::quat>& b, const std::vector<glm::quat>& dev,
                  const std::vector<glm::quat>& cpu) {
  ErrorStats devStats, cpuStats;
  std::size_t failures = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const glm::quat& bi = b.size() == 1 ? b[0] : b[i];
    const glm::dquat exact = composeExact(a[i], bi);
    const double scale = glm::length(toDouble(a[i])) * glm::length(toDouble(bi)) * kEps;
    auto err = [&](const glm::quat& r) {
      const glm::dquat d = toDouble(r);
      return std::max({std::abs(d.x - exact.x), std::abs(d.y - exact.y), std::abs(d.z - exact.z),
                       std::abs(d.w - exact.w)}) / scale;
    };
    const double ed = err(dev[i]), ec = err(cpu[i]);
    devStats.add(ed, i);
    cpuStats.add(ec, i);
    if (!(ed <= kComposeBoundEps && ec <= kComposeBoundEps) && failures++ < 5) {
      ADD_FAILURE() << label << " element " << i << ": device " << ed << " eps|a||b|, CPU " << ec;
    }
  }
  std::printf("[ measured ] %s: device %s; cpu %s\n", label.c_str(), devStats.summary("eps*|a||b|").c_str(),
              cpuStats.summary("eps*|a||b|").c_str());
  EXPECT_EQ(failures, 0u);
}

TEST_F(ComposeKernels, EachRandom) {
  RandomData rnd(701);
  std::vector<glm::quat> a(kBatch), b(kBatch), dev(kBatch), cpu(kBatch);
  for (std::size_t i = 0; i < kBatch; ++i) {
    a[i] = rnd.quat(1e-3, 1e3);
    b[i] = rnd.quat(1e-3, 1e3);
  }
  gpu().compose(a, b, dev);
  cpuEngine().compose(a, b, cpu);
  checkCompose("compose_each", a, b, dev, cpu);
  std::vector<glm::quat> inPlace = a;
  gpu().compose(inPlace, b, inPlace);
  EXPECT_EQ(0, std::memcmp(inPlace.data(), dev.data(), dev.size() * sizeof(glm::quat)));
  inPlace = b;
  gpu().compose(a, inPlace, inPlace);
  EXPECT_EQ(0, std::memcmp(inPlace.data(), dev.data(), dev.size() * sizeof(glm::quat)));
}

TEST_F(ComposeKernels, RightRandom) {
  RandomData rnd(702);
  std::vector<glm::quat> a(kBatch), dev(kBatch), cpu(kBatch);
  for (auto& x : a) x = rnd.quat(1e-3, 1e3);
  const glm::quat b = rnd.quat(0.5, 2);
  gpu().compose(a, b, dev);
  cpuEngine().compose(a, b, cpu);
  checkCompose("compose_right", a, {b}, dev, cpu);
}

TEST_F(ComposeKernels, Semantics) {
  // a·b applies b first: rotating by the product equals rotating by b, then by a.
  RandomData rnd(703);
  std::vector<glm::quat> a(1000), b(1000), ab(1000);
  for (std::size_t i = 0; i < a.size(); ++i) {
    a[i] = rnd.unitQuat();
    b[i] = rnd.unitQuat();
  }
  gpu().compose(a, b, ab);
  for (std::size_t i = 0; i < a.size(); ++i) {
    const glm::vec3 p = rnd.point(1, 10);
    const glm::dvec3 viaProduct = rotateExact(ab[i], p);
    const glm::dvec3 stepwise = rotateExact(a[i], glm::vec3(rotateExact(b[i], p)));
    EXPECT_LE(glm::length(viaProduct - stepwise), 1e-5 * glm::length(glm::dvec3(p))) << i;
  }
  // Identity on either side changes nothing, bit for bit.
  std::vector<glm::quat> out(a.size());
  gpu().compose(a, q(1, 0, 0, 0), out);
  EXPECT_EQ(0, std::memcmp(out.data(), a.data(), a.size() * sizeof(glm::quat)));
}

TEST_F(ComposeKernels, NonFiniteElement) {
  RandomData rnd(704);
  std::vector<glm::quat> a(100), b(100), out(100);
  for (std::size_t i = 0; i < a.size(); ++i) {
    a[i] = rnd.unitQuat();
    b[i] = rnd.unitQuat();
  }
  a[3].y = kNaN;
  b[4].w = kInf;
  gpu().compose(a, b, out);
  for (std::size_t i = 0; i < out.size(); ++i) {
    const bool finite = std::isfinite(out[i].x) && std::isfinite(out[i].y) && std::isfinite(out[i].z) &&
                        std::isfinite(out[i].w);
    EXPECT_EQ(finite, i != 3 && i != 4) << i;
  }
}

}  // namespace
}  // namespace vkrot::test
