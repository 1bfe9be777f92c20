// The engine and the Vulkan layer around the kernels: that the suite really runs on a device,
// that the validation layer is live, splitting into chunks, argument checks, device selection,
// the no-driver message and failure paths.
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "gpu/context.hpp"
#include "gpu/vk_error.hpp"
#include "support/engines.hpp"
#include "support/gpu_environment.hpp"
#include "support/scoped_env.hpp"
#include "support/kernel_inputs.hpp"
#include "support/random_data.hpp"
#include "vkrot/engine.hpp"

namespace vkrot::test {
namespace {

using ::testing::HasSubstr;

// Expects fn to throw vkrot::Error of `kind` whose message contains `text`.
template <class Fn>
void expectError(Fn&& fn, Error::Kind kind, const std::string& text) {
  try {
    fn();
    ADD_FAILURE() << "no vkrot::Error thrown; expected one containing '" << text << "'";
  } catch (const Error& e) {
    EXPECT_EQ(static_cast<int>(e.kind()), static_cast<int>(kind)) << e.what();
    EXPECT_THAT(e.what(), HasSubstr(text));
  }
}

// ------------------------------------------------------------------ the device and validation

class DeviceTest : public GpuTest {};

TEST_F(DeviceTest, SuiteRunsOnAVulkanDevice) {
  // Fails (never skips) when the suite could not get a device, so CI cannot pass on skips.
  ASSERT_EQ(gpu().backend(), Backend::Vulkan);
  ASSERT_NE(gpu().device(), nullptr);
  std::printf("[ device   ] tests ran on %s\n", gpu().describe().c_str());
  EXPECT_FALSE(gpu().device()->name.empty());
  EXPECT_TRUE(gpu().device()->usable);
}

TEST_F(DeviceTest, ValidationLayerIsActiveAndReportsMisuse) {
  if (!GpuEnvironment::validationActive() && std::getenv("VKROT_ALLOW_NO_VALIDATION")) {
    GTEST_SKIP() << "validation layer not installed and VKROT_ALLOW_NO_VALIDATION is set";
  }
  ASSERT_TRUE(GpuEnvironment::validationActive())
      << "VK_LAYER_KHRONOS_validation is not installed: run scripts/install-deps.sh";
  gpu::ContextOptions options;
  options.validation = true;
  std::vector<ValidationMessage> seen;
  options.onValidationMessage = [&](const ValidationMessage& m) { seen.push_back(m); };
  gpu::Context context(options);
  {
    // A zero-sized buffer is invalid usage (VUID-VkBufferCreateInfo-size-00912); lavapipe itself
    // does not mind, only the layer can report it.
    vk::BufferCreateInfo info({}, 0, vk::BufferUsageFlagBits::eStorageBuffer);
    VkBuffer buffer = VK_NULL_HANDLE;
    const auto& d = context.device();
    (void)d.getDispatcher()->vkCreateBuffer(static_cast<VkDevice>(*d),
                                            reinterpret_cast<const VkBufferCreateInfo*>(&info),
                                            nullptr, &buffer);
    if (buffer) d.getDispatcher()->vkDestroyBuffer(static_cast<VkDevice>(*d), buffer, nullptr);
  }
  ASSERT_FALSE(seen.empty()) << "the validation layer reported nothing";
  EXPECT_EQ(seen.front().severity, ValidationMessage::Severity::Error);
  EXPECT_THAT(seen.front().text, HasSubstr("VUID-VkBufferCreateInfo-size"));
}

TEST_F(DeviceTest, ListDevicesMarksTheChosenOne) {
  const auto devices = listDevices();
  ASSERT_FALSE(devices.empty());
  int chosen = 0;
  for (const auto& d : devices) {
    chosen += d.chosen;
    EXPECT_FALSE(d.name.empty());
    EXPECT_FALSE(d.type.empty());
    EXPECT_GT(d.maxStorageBufferRange, 0u);
    EXPECT_GT(d.maxWorkGroupCount, 0u);
    if (d.chosen) {
      EXPECT_EQ(d.name, gpu().device()->name);
    }
  }
  EXPECT_EQ(chosen, 1);
}

TEST_F(DeviceTest, SelectByNameIndexAndEnvironment) {
  const std::string name = gpu().device()->name;
  const std::string index = std::to_string(gpu().device()->index);
  auto options = GpuEnvironment::options();
  options.device = index;
  EXPECT_EQ(Engine(options).device()->name, name);
  options.device = name.substr(0, 4);  // a part of the name, any case
  for (auto& c : options.device) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  EXPECT_EQ(Engine(options).device()->name, name);
  {
    ScopedEnv env("VKROT_DEVICE", index.c_str());
    options.device.clear();
    EXPECT_EQ(Engine(options).device()->name, name);
  }
  {
    ScopedEnv env("VKROT_DEVICE", "no-such-device-anywhere");
    options.device.clear();
    expectError([&] { Engine e(options); }, Error::Kind::NoDevice, "no Vulkan device matches 'no-such-device-anywhere'");
    options.device = index;  // the option overrides the environment
    EXPECT_EQ(Engine(options).device()->name, name);
  }
  options.device = "99";
  expectError([&] { Engine e(options); }, Error::Kind::NoDevice, "the devices are:");
}

TEST(NoDriver, SaysSoAndNamesThePackage) {
  ScopedEnv env("VK_DRIVER_FILES", "/nonexistent");
  ScopedEnv env2("VK_ICD_FILENAMES", "/nonexistent");
  EngineOptions options;
  options.backend = Backend::Vulkan;  // the default, Auto, would fall back to the CPU fast path
  expectError([&] { Engine e(options); }, Error::Kind::NoDevice, "mesa-vulkan-drivers");
  expectError([&] { (void)listDevices(); }, Error::Kind::NoDevice, "no Vulkan driver");
  // The CPU backend needs no driver at all.
  options.backend = Backend::Cpu;
  Engine cpu(options);
  std::vector<glm::vec3> p{{1, 0, 0}};
  cpu.rotateAxisAngle(glm::dvec3(0, 0, 1), 3.14159265358979 / 2, p);
  EXPECT_NEAR(p[0].y, 1.0f, 1e-6f);
}

TEST(NoDriver, ADeviceSelectorFailsRatherThanFallingBack) {
  ScopedEnv env("VK_DRIVER_FILES", "/nonexistent");
  ScopedEnv env2("VK_ICD_FILENAMES", "/nonexistent");
  EngineOptions options;  // Backend::Auto
  options.device = "99";
  EXPECT_EQ(resolveBackend(options).backend, Backend::Vulkan);
  expectError([&] { Engine e(options); }, Error::Kind::NoDevice, "no Vulkan driver");
  options.device.clear();
  ScopedEnv selector("VKROT_DEVICE", "llvmpipe");
  EXPECT_EQ(resolveBackend(options).reason, "device 'llvmpipe' selected by VKROT_DEVICE");
  expectError([&] { Engine e(options); }, Error::Kind::NoDevice, "no Vulkan driver");
}

// ------------------------------------------------------------------ chunking

class ChunkTest : public GpuTest {
 protected:
  // An engine whose limits force tiny chunks: 4096-byte bindings and 3 workgroups of 64.
  Engine tiny() {
    auto options = GpuEnvironment::options();
    options.maxStorageBufferRange = 4096;
    options.maxWorkGroupCount = 3;
    return Engine(options);
  }
};

TEST_F(ChunkTest, EveryKernelGivesTheSameBitsWhenSplit) {
  Engine small = tiny();
  RandomData rnd(901);
  // 192 elements per chunk here (3 groups of 64); sizes around chunk boundaries and many chunks.
  for (std::size_t n : {0u, 1u, 191u, 192u, 193u, 255u, 257u, 384u, 385u, 5000u}) {
    SCOPED_TRACE("N = " + std::to_string(n));
    const Inputs in(n, 901 + n);
    const auto& p3 = in.p3;
    const auto& p4 = in.p4;
    const auto& aa = in.aa;
    const auto& qa = in.qa;
    const auto& qb = in.qb;
    const auto& t = in.t;
    auto same = [](const auto& a, const auto& b, const char* what) {
      // (memcmp's pointers must not be null, even for 0 bytes: empty vectors are skipped.)
      EXPECT_TRUE(a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(a[0])) == 0)
          << what;
    };
    auto both = [&](auto&& run, auto out, const char* what) {
      auto a = out, b = out;
      run(gpu(), a);
      run(small, b);
      same(a, b, what);
    };
    const glm::quat r = rnd.unitQuat();
    both([&](Engine& e, auto& o) { e.rotate(r, ConstPointSpan(p3), PointSpan(o)); }, p3, "rotate_quat vec3");
    both([&](Engine& e, auto& o) { e.rotate(r, ConstPointSpan(p4), PointSpan(o)); }, p4, "rotate_quat vec4");
    both([&](Engine& e, auto& o) { e.rotate(qa, ConstPointSpan(p3), PointSpan(o)); }, p3, "rotate_quat_each vec3");
    both([&](Engine& e, auto& o) { e.rotate(qa, ConstPointSpan(p4), PointSpan(o)); }, p4, "rotate_quat_each vec4");
    both([&](Engine& e, auto& o) { e.rotateAxisAngle({1, 2, 3}, 0.7, ConstPointSpan(p3), PointSpan(o)); }, p3, "rotate_axis_angle");
    both([&](Engine& e, auto& o) { e.rotateAxisAngle(aa, ConstPointSpan(p4), PointSpan(o)); }, p4, "rotate_axis_angle_each");
    both([&](Engine& e, auto& o) { e.slerp(qa, qb, t, o); }, qa, "slerp_each");
    const glm::quat u0 = rnd.unitQuat(), u1 = rnd.unitQuat();
    both([&](Engine& e, auto& o) { e.slerp(u0, u1, t, o); }, qa, "slerp_arc");
    both([&](Engine& e, auto& o) { e.compose(qa, qb, o); }, qa, "compose_each");
    both([&](Engine& e, auto& o) { e.compose(qa, u1, o); }, qa, "compose_right");
    // In place with chunks.
    auto inPlace = p3;
    small.rotate(r, inPlace);
    auto outOfPlace = p3;
    gpu().rotate(r, ConstPointSpan(p3), PointSpan(outOfPlace));
    same(inPlace, outOfPlace, "in place, split");
  }
}

TEST_F(ChunkTest, SplitsAtTheDevicesOwnWorkgroupLimit) {
  // More points than one dispatch can cover (maxComputeWorkGroupCount x 64), so the call is
  // split by the device's real limit; compared with the CPU reference point by point.
  const auto* info = gpu().device();
  const std::size_t perDispatch = std::size_t(info->maxWorkGroupCount) * 64;
  if (perDispatch > (std::size_t(1) << 24)) {
    GTEST_SKIP() << "this device allows " << perDispatch << " invocations per dispatch; splitting is covered by EveryKernelGivesTheSameBitsWhenSplit";
  }
  const std::size_t n = perDispatch + 1000;
  RandomData rnd(902);
  std::vector<glm::vec3> points(n);
  for (auto& p : points) p = rnd.point();
  auto dev = points, cpu = points;
  const glm::quat r = rnd.unitQuat();
  gpu().rotate(r, dev);
  EngineOptions cpuOptions;
  cpuOptions.backend = Backend::Cpu;
  Engine(cpuOptions).rotate(r, cpu);
  std::size_t mismatches = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (glm::length(glm::dvec3(dev[i]) - glm::dvec3(cpu[i])) > 8 * FLT_EPSILON * glm::length(glm::dvec3(points[i]))) ++mismatches;
  }
  EXPECT_EQ(mismatches, 0u) << "of " << n << " points";
}

TEST_F(ChunkTest, WorkgroupSizeIsASpecializationConstant) {
  RandomData rnd(903);
  std::vector<glm::vec3> points(10000);
  for (auto& p : points) p = rnd.point();
  const glm::quat r = rnd.unitQuat();
  auto reference = points;
  gpu().rotate(r, reference);
  for (std::uint32_t size : {1u, 32u, 128u, 256u}) {
    auto options = GpuEnvironment::options();
    options.workgroupSize = size;
    Engine e(options);
    auto out = points;
    e.rotate(r, out);
    EXPECT_EQ(0, std::memcmp(out.data(), reference.data(), out.size() * sizeof(out[0]))) << size;
  }
  auto options = GpuEnvironment::options();
  options.workgroupSize = 1u << 20;
  expectError([&] { Engine e(options); }, Error::Kind::InvalidArgument, "exceeds the device's limit");
}

// ------------------------------------------------------------------ arguments

class ArgumentTest : public BackendTest {};

INSTANTIATE_TEST_SUITE_P(Backends, ArgumentTest,
                         ::testing::Values(Backend::Vulkan, Backend::Cpu, Backend::CpuFast),
                         [](const auto& info) {
                           std::string name = toString(info.param);  // "cpu-fast" -> "cpu_fast"
                           for (auto& c : name) c = c == '-' ? '_' : c;
                           return name;
                         });

TEST_P(ArgumentTest, RejectedBeforeAnyWork) {
  const auto kInvalid = Error::Kind::InvalidArgument;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  std::vector<glm::vec3> p(10, glm::vec3(1, 2, 3)), p9(9);
  std::vector<glm::vec4> p4(10);
  const auto original = p;
  std::vector<glm::quat> qs(10, q(1, 0, 0, 0)), q9(9, q(1, 0, 0, 0)), out(10);
  std::vector<float> t(10, 0.5f), t9(9);
  Engine& e = engine();

  expectError([&] { e.rotate(q(0, 0, 0, 0), p); }, kInvalid, "rotate: the quaternion is zero");
  expectError([&] { e.rotate(q(nan, 0, 0, 0), p); }, kInvalid, "non-finite");
  expectError([&] { e.rotate(q(1, inf, 0, 0), p); }, kInvalid, "non-finite");
  expectError([&] { e.rotate(q(1, 0, 0, 0), ConstPointSpan(p), PointSpan(p9)); }, kInvalid, "has 10 elements but");
  expectError([&] { e.rotate(q(1, 0, 0, 0), ConstPointSpan(p), PointSpan(p4)); }, kInvalid, "different layouts");
  expectError([&] { e.rotate(q9, p); }, kInvalid, "the quaternions has 9 elements");
  expectError([&] { e.rotateAxisAngle(glm::dvec3(0), 1.0, p); }, kInvalid, "axis is zero but the angle is not");
  expectError([&] { e.rotateAxisAngle(glm::dvec3(1, 0, 0), double(nan), p); }, kInvalid, "angle is not finite");
  expectError([&] { e.rotateAxisAngle(glm::dvec3(inf, 0, 0), 1.0, p); }, kInvalid, "non-finite");
  expectError([&] { e.rotateAxisAngle(std::vector<glm::vec4>(3), p); }, kInvalid, "has 3 elements");
  expectError([&] { e.slerp(qs, q9, t, out); }, kInvalid, "q1 has 9");
  expectError([&] { e.slerp(qs, qs, t9, out); }, kInvalid, "t has 9");
  expectError([&] { e.slerp(q(0, 0, 0, 0), q(1, 0, 0, 0), t, out); }, kInvalid, "start quaternion is zero");
  expectError([&] { e.slerp(q(1, 0, 0, 0), q(1, nan, 0, 0), t, out); }, kInvalid, "end quaternion has a non-finite");
  expectError([&] { e.compose(qs, q9, out); }, kInvalid, "b has 9");
  expectError([&] { e.compose(qs, q(0, 0, 0, 0), out); }, kInvalid, "right-hand quaternion b is zero");
  // Partial overlap of input and output is refused; the same array (in place) is fine.
  std::vector<glm::vec3> big(20, glm::vec3(1, 0, 0));
  expectError([&] {
    e.rotate(q(1, 0, 0, 0), ConstPointSpan(std::span<const glm::vec3>(big).subspan(0, 10)),
             PointSpan(std::span<glm::vec3>(big).subspan(5, 10)));
  }, kInvalid, "overlap partially");
  std::vector<glm::quat> qq(20, q(1, 0, 0, 0));
  expectError([&] {
    e.compose(std::span<const glm::quat>(qq).subspan(0, 10), q(1, 0, 0, 0), std::span<glm::quat>(qq).subspan(1, 10));
  }, kInvalid, "overlap partially");
  // Nothing was touched by the rejected calls.
  EXPECT_EQ(0, std::memcmp(p.data(), original.data(), p.size() * sizeof(p[0])));
  // Zero axis with zero angle is the identity, not an error; N = 0 is fine everywhere.
  e.rotateAxisAngle(glm::dvec3(0), 0.0, p);
  EXPECT_EQ(0, std::memcmp(p.data(), original.data(), p.size() * sizeof(p[0])));
  std::vector<glm::vec3> none;
  e.rotate(q(1, 0, 0, 0), none);
  e.slerp(std::span<const glm::quat>(), std::span<const glm::quat>(), std::span<const float>(), std::span<glm::quat>());
}

TEST_P(ArgumentTest, ValidationSpeaksOfTheCall) {
  // Messages are sentences a user can act on and say which call and which argument.
  std::vector<glm::vec3> p(3);
  try {
    engine().rotate(q(0, 0, 0, 0), p);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "rotate: the quaternion is zero (0, 0, 0, 0), which is no rotation");
  }
}

// ------------------------------------------------------------------ failures of the device

class FailureTest : public GpuTest {
 protected:
  void TearDown() override {
    gpu::testing::clearFaults();
    GpuTest::TearDown();
  }
};

TEST_F(FailureTest, OutOfMemoryIsReportedAndTheEngineRecovers) {
  Engine e(GpuEnvironment::options());
  std::vector<glm::vec3> p(1000, glm::vec3(1, 0, 0));
  gpu::testing::injectFault(gpu::FaultPoint::AllocateMemory, vk::Result::eErrorOutOfDeviceMemory);
  const auto before = p;
  expectError([&] { e.rotate(q(0, 0, 0, 1), p); }, Error::Kind::Vulkan, "VK_ERROR_OUT_OF_DEVICE_MEMORY");
  EXPECT_EQ(0, std::memcmp(p.data(), before.data(), p.size() * sizeof(p[0]))) << "output touched";
  e.rotate(q(0, 0, 0, 1), p);  // the next call works
  EXPECT_FLOAT_EQ(p[0].x, -1.0f);
}

TEST_F(FailureTest, SubmitFailureIsReported) {
  Engine e(GpuEnvironment::options());
  std::vector<glm::vec3> p(1000, glm::vec3(1, 0, 0));
  gpu::testing::injectFault(gpu::FaultPoint::Submit, vk::Result::eErrorOutOfHostMemory);
  expectError([&] { e.rotate(q(0, 0, 0, 1), p); }, Error::Kind::Vulkan, "running kernel rotate_quat");
  e.rotate(q(0, 0, 0, 1), p);
  EXPECT_FLOAT_EQ(p[0].x, -1.0f);
}

TEST_F(FailureTest, DeviceLossIsFinal) {
  // A device of its own: a lost device is lost for every Engine sharing it.
  auto options = GpuEnvironment::options();
  options.shareDevice = false;
  Engine e(options);
  std::vector<glm::vec3> p(100, glm::vec3(1, 0, 0));
  gpu::testing::injectFault(gpu::FaultPoint::Wait, vk::Result::eErrorDeviceLost);
  try {
    e.rotate(q(0, 0, 0, 1), p);
    FAIL() << "no error";
  } catch (const Error& err) {
    EXPECT_EQ(err.vkResult(), VK_ERROR_DEVICE_LOST);
    EXPECT_THAT(err.what(), HasSubstr("create a new Engine"));
  }
  expectError([&] { e.rotate(q(0, 0, 0, 1), p); }, Error::Kind::Vulkan, "lost in an earlier call");
}

}  // namespace
}  // namespace vkrot::test
