// What is particular to the CPU fast path (Backend::CpuFast, src/cpufast/): the same bits for
// every thread count, every position of an element in its SIMD vector, every output alignment
// and every SIMD target this CPU can run; describe(); and how Backend::Auto chooses. Every
// kernel's accuracy on CpuFast (against the float reference and the long-double oracle) is in
// the backend-parameterised suites kernels_test.cpp and kernels_quat_test.cpp.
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
#include "support/engines.hpp"
#include "support/kernel_cases.hpp"
#include "support/random_data.hpp"
#include "support/scoped_env.hpp"
#include "vkrot/engine.hpp"

namespace vkrot::test {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr double kPi = std::numbers::pi;

Engine& fast() { return cpuFastEngine(); }

// ---------------------------------------------------------------- threads and positions

// Restores the real CPU's targets when a test that forced one ends.
struct ForcedTargets {
  ~ForcedTargets() { hwy::SetSupportedTargetsForTest(0); }
};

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

// ---------------------------------------------------------------- quaternion kernels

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
