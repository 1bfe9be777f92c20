// Every point kernel on every backend (Vulkan, CpuFast, Cpu) against the float CPU reference
// (Backend::Cpu) and the long-double oracle (tests/support/double_reference.hpp), both layouts,
// in place and out of place: seeded random batches of 2^20 points, odd sizes around every SIMD
// width and workgroup, edge parameters and non-finite elements. Bounds (tests/support/checks.hpp):
// each result, and the reference's, within 8 eps |p| of the exact one and of each other; the
// CPU fast path gives the reference's very bits where it promises them (all but
// rotate_axis_angle_each, which has its own sin and cos). Slerp and compose:
// kernels_quat_test.cpp. CpuFast's threads and SIMD targets: cpufast_test.cpp.
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

#include "engine/engine_access.hpp"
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
// Sizes around every vector width (1, 4, 8, 16 floats), the CPU fast path's parallel threshold
// (64 K) and the device's workgroups and tuned-kernel blocks (64, 256, 2048).
const std::vector<std::size_t> kSizes{0,   1,   3,   7,    15,   17,   63,   64,   65,   255,
                                      256, 257, 2047, 2048, 2051, 2056, 2057, 4101, 65537};
// Edge cases and random points, special ones first, in a batch that is not a whole number of
// the CPU-device kernels' blocks: the tuned kernel takes the special points, the plain one the
// last few (small calls run the plain kernel alone; see kPlainBelow in src/gpu/runtime.cpp).
constexpr std::size_t kEdgeBatch = 3003;

// ---------------------------------------------------------------- the suite's parameters

enum class Layout { PackedXyz, Xyzw };

class PointKernels : public ::testing::TestWithParam<std::tuple<Backend, Layout>> {
 protected:
  void SetUp() override {
    ASSERT_NE(engineFor(backend()), nullptr)
        << "no Vulkan device to run on: " << GpuEnvironment::setupError();
  }
  Backend backend() const { return std::get<0>(GetParam()); }
  // Random batch size: 2^20, but 2^16 on the Cpu backend, which is the reference itself (its
  // accuracy against the oracle over millions of cases is reference_test's).
  std::size_t batch() const { return backend() == Backend::Cpu ? kBatch / 16 : kBatch; }
  Engine& dev() { return *engineFor(backend()); }
  // Calls f.template operator()<P>() with the layout's point type.
  template <class F>
  void forLayout(F&& f) {
    if (std::get<1>(GetParam()) == Layout::PackedXyz) {
      f.template operator()<glm::vec3>();
    } else {
      f.template operator()<glm::vec4>();
    }
  }
  // The label of a check: "<backend> <kernel> <layout> <what>".
  std::string label(PointKernel k, const std::string& what) const {
    return std::string(toString(backend())) + " " + name(k) + " " +
           (std::get<1>(GetParam()) == Layout::PackedXyz ? "PackedXyz" : "Xyzw") + " " + what;
  }
};

INSTANTIATE_TEST_SUITE_P(
    Backends, PointKernels,
    ::testing::Combine(::testing::Values(Backend::Vulkan, Backend::CpuFast, Backend::Cpu),
                       ::testing::Values(Layout::PackedXyz, Layout::Xyzw)),
    [](const auto& info) {
      return backendName({std::get<0>(info.param), info.index}) +
             (std::get<1>(info.param) == Layout::PackedXyz ? "_PackedXyz" : "_Xyzw");
    });

// Runs the case on the backend under test out of place and in place and on the CPU reference;
// checks in place == out of place, every point against the oracle and the reference (bounds of
// checks.hpp), and, on CpuFast, the reference's bits where the kernel promises them.
template <class P>
void checkPointCase(Engine& dev, const std::string& label, const PointCase<P>& c, bool report) {
  const std::vector<P> out = c.run(dev), ref = c.run(cpuEngine());
  std::vector<P> inPlace = c.in;
  c.run(dev, 0, inPlace, inPlace);
  EXPECT_EQ(countDifferent(inPlace, out), 0u) << label << ": in place differs from out of place";
  if (dev.backend() == Backend::CpuFast && c.bitExact()) {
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

// Element `bad`'s result is non-finite on the backend and the reference; every other one is
// finite and within the bounds.
template <class P>
void expectOnlyBadElement(Engine& dev, const std::string& label, const PointCase<P>& c,
                          std::size_t bad) {
  const std::vector<P> out = c.run(dev), ref = c.run(cpuEngine());
  PointAccuracy acc{label};
  for (std::size_t i = 0; i < c.in.size(); ++i) {
    if (i == bad) {
      EXPECT_FALSE(allFinite(xyz(out[i]))) << label << ": the bad element's result is finite";
      EXPECT_FALSE(allFinite(xyz(ref[i]))) << label << ": the reference's bad element is finite";
    } else {
      acc.add(i, c.in[i], out[i], ref[i], c.exact(i));
    }
  }
  EXPECT_EQ(acc.failures, 0u) << label << ": elements next to the bad one";
}

// ---------------------------------------------------------------- which kernels are under test

class KernelVariants : public GpuTest {};

TEST_F(KernelVariants, AreTheOnesThisRunIsFor) {
  // This binary runs its Vulkan instances once per device path (tests/CMakeLists.txt); make sure
  // each run really exercises the kernels it is meant to: the device-tuned variants of the rotate
  // kernels on a CPU device, the plain ones when forced.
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

// ---------------------------------------------------------------- every kernel

TEST_P(PointKernels, RandomBatch) {
  forLayout([&]<class P>() {
    for (PointKernel k : kPointKernels) {
      checkPointCase<P>(dev(), label(k, "random batch"), randomPointCase<P>(k, batch(), 1100 + int(k)), true);
    }
  });
}

TEST_P(PointKernels, Sizes) {
  forLayout([&]<class P>() {
    for (PointKernel k : kPointKernels) {
      for (std::size_t n : kSizes) {
        checkPointCase<P>(dev(), label(k, "N=" + std::to_string(n)), randomPointCase<P>(k, n, 1200 + n), false);
      }
    }
  });
}

TEST_P(PointKernels, EdgeQuaternions) {
  forLayout([&]<class P>() {
    RandomData rnd(102);
    auto points = specialPoints<P>();
    for (const auto& p : randomPoints<P>(rnd, kEdgeBatch - points.size())) points.push_back(p);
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
    for (const auto& [what, rot] : cases) {
      PointCase<P> c;
      c.in = points;
      c.rot = rot;
      checkPointCase<P>(dev(), label(PointKernel::RotateUnit, what), c, false);
    }
    // The identity leaves every point unchanged (exactly; -0 may come back as +0).
    std::vector<P> out(points.size());
    dev().rotate(q(1, 0, 0, 0), ConstPointSpan(std::span<const P>(points)), PointSpan(std::span<P>(out)));
    for (std::size_t i = 0; i < points.size(); ++i) EXPECT_TRUE(points[i] == out[i]) << "identity changed point " << i;
    // Per point: a pool of edge quaternions.
    PointCase<P> each;
    each.kernel = PointKernel::RotateEach;
    each.in = points;
    const glm::quat pool[] = {q(1, 0, 0, 0),  q(0, 1, 0, 0), q(0, 0, 1, 0),      q(0, 0, 0, 1),
                              q(-1, 0, 0, 0), q(h, 0, 0, h), q(1, 0.5e-7f, 0, 0), q(2, 0, 0, 0),
                              q(1e-20f, 0, 1e-20f, 0), q(0, 3e20f, 0, 3e20f)};
    for (std::size_t i = 0; i < points.size(); ++i) each.rots.push_back(pool[i % std::size(pool)]);
    checkPointCase<P>(dev(), label(PointKernel::RotateEach, "edge quaternions"), each, true);
  });
}

TEST_P(PointKernels, EdgeAxisAngles) {
  forLayout([&]<class P>() {
    RandomData rnd(302);
    auto points = specialPoints<P>();
    for (const auto& p : randomPoints<P>(rnd, kEdgeBatch - points.size())) points.push_back(p);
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
    for (const auto& [what, axis, angle] : cases) {
      PointCase<P> c;
      c.kernel = PointKernel::Rodrigues;
      c.in = points;
      c.axis = axis;
      c.angle = angle;
      checkPointCase<P>(dev(), label(PointKernel::Rodrigues, what), c, false);
    }
    // Per point: zero axes with zero angles, tiny angles, and on the CPU backends angles beyond
    // the fast path's vector sin/cos range (|angle| > 1e5 rad takes its scalar path). A device's
    // float sin/cos are not held to 8 eps for arguments of 1e5 rad and more.
    PointCase<P> each;
    each.kernel = PointKernel::RodriguesEach;
    each.in = points;
    const bool cpu = backend() != Backend::Vulkan;
    const std::vector<float> angles =
        cpu ? std::vector<float>{0.0f, 1e-7f, -1e-7f, 3.14159265f, 1e3f, -99999.0f, 100001.0f, 1e6f,
                                 -3e7f, 1e30f}
            : std::vector<float>{0.0f, 1e-7f, -1e-7f, 3.14159265f, 1e3f, -6.0f, 20.0f};
    for (std::size_t i = 0; i < points.size(); ++i) {
      each.aa.push_back(i % 13 == 0 ? glm::vec4(0, 0, 0, 0)
                                    : glm::vec4(glm::vec3(rnd.direction()), angles[i % angles.size()]));
    }
    checkPointCase<P>(dev(), label(PointKernel::RodriguesEach, "edge angles"), each, true);
  });
}

TEST_P(PointKernels, NonFiniteElements) {
  forLayout([&]<class P>() {
    // n = 37: index 3 sits inside a whole SIMD vector, 35 in the partial one at the end; n = 3003:
    // index 150 inside the device's first tuned block.
    for (auto [n, bad] : {std::pair<std::size_t, std::size_t>{37, 3}, {37, 35}, {kEdgeBatch, 150}, {kEdgeBatch, 0}}) {
      for (PointKernel k : kPointKernels) {
        for (float v : {kNaN, kInf, -kInf}) {
          auto c = randomPointCase<P>(k, n, 1400 + bad);
          c.in[bad].y = v;
          expectOnlyBadElement<P>(dev(), label(k, "non-finite point"), c, bad);
        }
      }
      for (const glm::quat& r : {q(0, 0, 0, 0), q(kNaN, 0, 0, 0), q(1, kInf, 0, 0), q(1, 0, -kInf, kNaN)}) {
        auto c = randomPointCase<P>(PointKernel::RotateEach, n, 1410 + bad);
        c.rots[bad] = r;
        expectOnlyBadElement<P>(dev(), label(PointKernel::RotateEach, "degenerate quaternion"), c, bad);
      }
      for (const glm::vec4& a : {glm::vec4(0, 0, 0, 1), glm::vec4(kNaN, 0, 1, 1), glm::vec4(0, 0, 1, kInf),
                                 glm::vec4(1, 0, 0, kNaN), glm::vec4(0, 1, 0, -kInf)}) {
        auto c = randomPointCase<P>(PointKernel::RodriguesEach, n, 1420 + bad);
        c.aa[bad] = a;
        expectOnlyBadElement<P>(dev(), label(PointKernel::RodriguesEach, "degenerate axis-angle"), c, bad);
      }
    }
  });
}

}  // namespace
}  // namespace vkrot::test
