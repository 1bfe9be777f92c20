// Embedding: an Engine on a device the test makes itself (its own instance with the validation
// layer, synchronization validation and a messenger of its own), vkrot::Recorder recording into
// the test's command buffers over the test's buffers. Every test ends with 0 validation
// messages, counted after the test's device is destroyed (so objects vkrot leaked would count).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <mutex>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <vulkan/vulkan_raii.hpp>

#include "vkrot/bounds.hpp"
#include "vkrot/record.hpp"
#include "vkrot/reference.hpp"

namespace {

using ::testing::HasSubstr;

VKAPI_ATTR VkBool32 VKAPI_CALL collect(VkDebugUtilsMessageSeverityFlagBitsEXT, VkDebugUtilsMessageTypeFlagsEXT,
                                       const VkDebugUtilsMessengerCallbackDataEXT* data, void* user) {
  static_cast<std::vector<std::string>*>(user)->push_back(data && data->pMessage ? data->pMessage : "?");
  return VK_FALSE;
}

// A host-visible, coherent storage buffer of the test's.
struct HostBuffer {
  vk::raii::Buffer buffer{nullptr};
  vk::raii::DeviceMemory memory{nullptr};
  void* mapped = nullptr;

  template <class T>
  T* as() const { return static_cast<T*>(mapped); }
  vkrot::BufferRef at(VkDeviceSize offset = 0) const { return {*buffer, offset}; }
};

// The application side: instance, device, queue, command buffer and fence, all the test's own.
struct CallerDevice {
  std::vector<std::string>& messages;  // the messenger's: outlives the device
  vk::raii::Context context;
  vk::raii::Instance instance{nullptr};
  vk::raii::DebugUtilsMessengerEXT messenger{nullptr};
  vk::raii::PhysicalDevice gpu{nullptr};
  std::uint32_t family = 0;
  std::uint32_t families = 0;
  vk::raii::Device device{nullptr};
  vk::raii::Queue queue{nullptr};
  vk::raii::CommandPool pool{nullptr};
  vk::raii::CommandBuffer cmd{nullptr};
  vk::raii::Fence fence{nullptr};
  std::mutex queueMutex;

  explicit CallerDevice(std::vector<std::string>& sink) : messages(sink) {
    // Before the instance: the layer reads its settings when the instance is made.
    ::setenv("VK_LAYER_ENABLES", "VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT", 0);
    const std::vector<const char*> layers{"VK_LAYER_KHRONOS_validation"};
    const std::vector<const char*> extensions{VK_EXT_DEBUG_UTILS_EXTENSION_NAME};
    const vk::DebugUtilsMessengerCreateInfoEXT messengerInfo(
        {}, vk::DebugUtilsMessageSeverityFlagBitsEXT::eWarning | vk::DebugUtilsMessageSeverityFlagBitsEXT::eError,
        vk::DebugUtilsMessageTypeFlagBitsEXT::eGeneral | vk::DebugUtilsMessageTypeFlagBitsEXT::eValidation |
            vk::DebugUtilsMessageTypeFlagBitsEXT::ePerformance,
        &collect, &messages);
    const vk::ApplicationInfo app("embed_test", 1, nullptr, 0, VK_API_VERSION_1_1);
    instance = vk::raii::Instance(context, vk::InstanceCreateInfo({}, &app, layers, extensions, &messengerInfo));
    messenger = vk::raii::DebugUtilsMessengerEXT(instance, messengerInfo);
    // No device, or no validation layer (vkCreateInstance throws): the test fails, never skips.
    vk::raii::PhysicalDevices all(instance);
    if (all.empty()) throw std::runtime_error("no Vulkan device: the embedding tests need one (lavapipe)");
    gpu = std::move(all.front());
    const auto props = gpu.getQueueFamilyProperties();
    families = static_cast<std::uint32_t>(props.size());
    while (family < families && !(props[family].queueFlags & vk::QueueFlagBits::eCompute)) ++family;
    if (family == families) throw std::runtime_error("the first Vulkan device has no compute queue");
    const float priority = 1.0f;
    const vk::DeviceQueueCreateInfo queueInfo({}, family, 1, &priority);
    device = vk::raii::Device(gpu, vk::DeviceCreateInfo({}, queueInfo));
    queue = device.getQueue(family, 0);
    pool = vk::raii::CommandPool(device, vk::CommandPoolCreateInfo(vk::CommandPoolCreateFlagBits::eResetCommandBuffer, family));
    cmd = std::move(vk::raii::CommandBuffers(device, vk::CommandBufferAllocateInfo(*pool, vk::CommandBufferLevel::ePrimary, 1)).front());
    fence = vk::raii::Fence(device, vk::FenceCreateInfo());
  }

  vkrot::ExternalDevice external() {
    vkrot::ExternalDevice e;
    e.instance = *instance;
    e.physicalDevice = *gpu;
    e.device = *device;
    e.queueFamily = family;
    e.queueIndex = 0;
    e.getInstanceProcAddr = context.getDispatcher()->vkGetInstanceProcAddr;
    e.queueMutex = &queueMutex;
    return e;
  }

  HostBuffer buffer(vk::DeviceSize bytes) {
    HostBuffer b;
    b.buffer = vk::raii::Buffer(device, vk::BufferCreateInfo({}, bytes, vk::BufferUsageFlagBits::eStorageBuffer));
    const auto req = b.buffer.getMemoryRequirements();
    const auto memory = gpu.getMemoryProperties();
    const auto want = vk::MemoryPropertyFlagBits::eHostVisible | vk::MemoryPropertyFlagBits::eHostCoherent;
    std::uint32_t type = 0;
    while (!((req.memoryTypeBits >> type) & 1u) || (memory.memoryTypes[type].propertyFlags & want) != want) ++type;
    b.memory = vk::raii::DeviceMemory(device, vk::MemoryAllocateInfo(req.size, type));
    b.buffer.bindMemory(*b.memory, 0);
    b.mapped = b.memory.mapMemory(0, VK_WHOLE_SIZE);
    return b;
  }

  void begin() {
    cmd.reset();
    cmd.begin(vk::CommandBufferBeginInfo(vk::CommandBufferUsageFlagBits::eOneTimeSubmit));
  }
  // Compute writes -> the next compute dispatch's reads and writes.
  void computeBarrier() {
    const vk::MemoryBarrier m(vk::AccessFlagBits::eShaderWrite, vk::AccessFlagBits::eShaderRead | vk::AccessFlagBits::eShaderWrite);
    cmd.pipelineBarrier(vk::PipelineStageFlagBits::eComputeShader, vk::PipelineStageFlagBits::eComputeShader, {}, m, nullptr, nullptr);
  }
  // Ends the command buffer with compute writes -> host reads, submits it and waits.
  void submitAndWait() {
    const vk::MemoryBarrier m(vk::AccessFlagBits::eShaderWrite, vk::AccessFlagBits::eHostRead);
    cmd.pipelineBarrier(vk::PipelineStageFlagBits::eComputeShader, vk::PipelineStageFlagBits::eHost, {}, m, nullptr, nullptr);
    cmd.end();
    device.resetFences(*fence);
    {
      std::lock_guard lock(queueMutex);
      queue.submit(vk::SubmitInfo({}, {}, *cmd), *fence);
    }
    ASSERT_EQ(device.waitForFences(*fence, VK_TRUE, UINT64_MAX), vk::Result::eSuccess);
  }
};

class Embed : public ::testing::Test {
 protected:
  void SetUp() override { caller_ = std::make_unique<CallerDevice>(messages_); }
  void TearDown() override {
    caller_.reset();  // destroys the device: anything vkrot left on it would be reported now
    EXPECT_THAT(messages_, ::testing::IsEmpty());
  }
  CallerDevice& caller() { return *caller_; }

  std::vector<std::string> messages_;
  std::unique_ptr<CallerDevice> caller_;
};

std::vector<glm::vec4> randomPoints(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-50.0f, 50.0f);
  std::vector<glm::vec4> p(n);
  for (auto& v : p) v = {u(rng), u(rng), u(rng), 1.0f};
  return p;
}

std::vector<glm::quat> randomQuats(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g;
  std::vector<glm::quat> q(n);
  for (auto& v : q) v = vkrot::ref::quatFromXyzw(g(rng), g(rng), g(rng), g(rng));
  return q;
}

vkrot::EngineOptions cpuOptions() {
  vkrot::EngineOptions o;
  o.backend = vkrot::Backend::Cpu;
  return o;
}
vkrot::EngineOptions validationOptions() {
  vkrot::EngineOptions o;
  o.validation = true;
  return o;
}

template <class T>
void expectBitsEqual(const T* got, const std::vector<T>& want, const char* what) {
  ASSERT_EQ(std::memcmp(got, want.data(), want.size() * sizeof(T)), 0) << what << ": record() and the host-array call differ";
}

}  // namespace

// The test's device is really under the validation layer: a missing barrier between two dependent
// record() calls is reported by synchronization validation.
TEST_F(Embed, MissingBarrierIsReportedBySynchronizationValidation) {
  vkrot::Engine engine(caller().external());
  vkrot::Recorder recorder(engine);
  auto points = caller().buffer(64 * 16);
  auto data = randomPoints(64, 1);
  std::memcpy(points.mapped, data.data(), 64 * 16);
  caller().begin();
  recorder.record(*caller().cmd, vkrot::op::Rotate{vkrot::ref::quatFromWxyz(1.0f, 0.2f, 0.0f, 0.0f), points.at(), points.at(), 64});
  recorder.record(*caller().cmd, vkrot::op::Transform{vkrot::Pose::fromRotation({1, 0, 0, 0}, {1, 2, 3}), points.at(), points.at(), 64});
  caller().submitAndWait();
  EXPECT_THAT(messages_, ::testing::Contains(HasSubstr("SYNC-HAZARD")));
  messages_.clear();
}

// Every operation recorded into the caller's command buffer gives the very bits of the same call
// made with host arrays on the same engine (which submits to the caller's queue under its mutex).
TEST_F(Embed, EveryOperationMatchesTheHostArrayCall) {
  vkrot::Engine engine(caller().external());
  vkrot::Recorder recorder(engine);
  constexpr std::size_t n = 1001;
  const auto p4 = randomPoints(n, 2);
  std::vector<glm::vec3> p3(n);
  for (std::size_t i = 0; i < n; ++i) p3[i] = glm::vec3(p4[i]);
  const auto qa = randomQuats(n, 3), qb = randomQuats(n, 4);
  std::vector<float> t(n);
  for (std::size_t i = 0; i < n; ++i) t[i] = float(i) / float(n - 1);
  std::vector<glm::vec4> axisAngle(n);
  for (std::size_t i = 0; i < n; ++i) axisAngle[i] = {qa[i].x, qa[i].y, qa[i].z, 3.0f * qb[i].w};

  auto in4 = caller().buffer(n * 16), in3 = caller().buffer(n * 12), out4 = caller().buffer(n * 16);
  auto out3 = caller().buffer(n * 12), a = caller().buffer(n * 16), b = caller().buffer(n * 16);
  auto tb = caller().buffer(n * 4), aa = caller().buffer(n * 16), outq = caller().buffer(n * 16);
  std::memcpy(in4.mapped, p4.data(), n * 16);
  std::memcpy(in3.mapped, p3.data(), n * 12);
  std::memcpy(a.mapped, qa.data(), n * 16);
  std::memcpy(b.mapped, qb.data(), n * 16);
  std::memcpy(tb.mapped, t.data(), n * 4);
  std::memcpy(aa.mapped, axisAngle.data(), n * 16);

  const glm::quat q = vkrot::ref::quatFromWxyz(0.3f, -0.5f, 0.7f, 0.1f);
  const vkrot::Pose pose = vkrot::Pose::fromRotation({0.5, 0.5, -0.5, 0.5}, {10.0, -3.0, 0.25});
  const vkrot::Pose end = vkrot::Pose::fromRotation({0.0, 1.0, 0.0, 0.0}, {-1.0, 2.0, 3.0});
  using L = vkrot::PointLayout;
  std::vector<glm::vec4> want4(n);
  std::vector<glm::vec3> want3(n);
  std::vector<glm::quat> wantq(n);
  auto run = [&](auto op) {
    caller().begin();
    recorder.record(*caller().cmd, op);
    caller().submitAndWait();
    recorder.reset();
  };

  run(vkrot::op::Rotate{q, in4.at(), out4.at(), n});
  engine.rotate(q, p4, want4);
  expectBitsEqual(out4.as<glm::vec4>(), want4, "rotate xyzw");
  run(vkrot::op::Rotate{q, in3.at(), out3.at(), n, L::Xyz});
  engine.rotate(q, p3, want3);
  expectBitsEqual(out3.as<glm::vec3>(), want3, "rotate xyz");
  run(vkrot::op::RotateEach{a.at(), in4.at(), out4.at(), n});
  engine.rotate(qa, p4, want4);
  expectBitsEqual(out4.as<glm::vec4>(), want4, "rotate each");
  run(vkrot::op::RotateAxisAngle{{1.0, 2.0, -0.5}, 0.75, in3.at(), out3.at(), n, L::Xyz});
  engine.rotateAxisAngle({1.0, 2.0, -0.5}, 0.75, p3, want3);
  expectBitsEqual(out3.as<glm::vec3>(), want3, "rotateAxisAngle");
  run(vkrot::op::RotateAxisAngleEach{aa.at(), in4.at(), out4.at(), n});
  engine.rotateAxisAngle(axisAngle, p4, want4);
  expectBitsEqual(out4.as<glm::vec4>(), want4, "rotateAxisAngle each");
  run(vkrot::op::Transform{pose, in4.at(), out4.at(), n});
  engine.transform(pose, p4, want4);
  expectBitsEqual(out4.as<glm::vec4>(), want4, "transform");
  run(vkrot::op::TransformInterpolated{pose, end, tb.at(), in3.at(), out3.at(), n, L::Xyz});
  engine.transformInterpolated(pose, end, t, p3, want3);
  expectBitsEqual(out3.as<glm::vec3>(), want3, "transformInterpolated");
  run(vkrot::op::Slerp{a.at(), b.at(), tb.at(), outq.at(), n});
  engine.slerp(qa, qb, t, wantq);
  expectBitsEqual(outq.as<glm::quat>(), wantq, "slerp");
  run(vkrot::op::SlerpArc{qa[0], qb[0], tb.at(), outq.at(), n, vkrot::SlerpPath::Direct});
  engine.slerp(qa[0], qb[0], t, wantq, vkrot::SlerpPath::Direct);
  expectBitsEqual(outq.as<glm::quat>(), wantq, "slerp arc");
  run(vkrot::op::Compose{a.at(), b.at(), outq.at(), n});
  engine.compose(qa, qb, wantq);
  expectBitsEqual(outq.as<glm::quat>(), wantq, "compose");
  run(vkrot::op::ComposeRight{a.at(), q, outq.at(), n});
  engine.compose(qa, q, wantq);
  expectBitsEqual(outq.as<glm::quat>(), wantq, "compose right");
}

// compose -> per-point rotate (in place) -> slerp, one command buffer with the barriers the
// header asks for, under synchronization validation; results against the double reference.
TEST_F(Embed, ChainInOneCommandBuffer) {
  vkrot::Engine engine(caller().external());
  vkrot::Recorder recorder(engine);
  constexpr std::size_t n = 4099;
  const auto points = randomPoints(n, 5);
  const auto qa = randomQuats(n, 6), qb = randomQuats(n, 7), q1 = randomQuats(n, 8);
  std::vector<float> t(n);
  for (std::size_t i = 0; i < n; ++i) t[i] = float(i % 17) / 16.0f;
  // Both quaternion inputs in one buffer, at offsets 0 and n * 16: ranges of one VkBuffer.
  auto quats = caller().buffer(2 * n * 16), composed = caller().buffer(n * 16), p = caller().buffer(n * 16);
  auto q1b = caller().buffer(n * 16), tb = caller().buffer(n * 4), s = caller().buffer(n * 16);
  std::memcpy(quats.mapped, qa.data(), n * 16);
  std::memcpy(quats.as<glm::quat>() + n, qb.data(), n * 16);
  std::memcpy(p.mapped, points.data(), n * 16);
  std::memcpy(q1b.mapped, q1.data(), n * 16);
  std::memcpy(tb.mapped, t.data(), n * 4);

  caller().begin();
  recorder.record(*caller().cmd, vkrot::op::Compose{quats.at(0), quats.at(n * 16), composed.at(), n});
  caller().computeBarrier();
  recorder.record(*caller().cmd, vkrot::op::RotateEach{composed.at(), p.at(), p.at(), n});
  recorder.record(*caller().cmd, vkrot::op::Slerp{composed.at(), q1b.at(), tb.at(), s.at(), n});
  caller().submitAndWait();
  EXPECT_EQ(recorder.dispatches(), 3u);

  const double eps = vkrot::bounds::kEps;
  std::vector<glm::quat> wantComposed(n), wantSlerp(n);
  vkrot::Engine cpu(cpuOptions());
  cpu.compose(qa, qb, wantComposed);
  std::vector<glm::quat> gotComposed(composed.as<glm::quat>(), composed.as<glm::quat>() + n);
  cpu.slerp(gotComposed, q1, t, wantSlerp);
  double worstRotate = 0, worstSlerp = 0;
  for (std::size_t i = 0; i < n; ++i) {
    // compose: a handful of float products and sums per component (FMA contraction may differ).
    const glm::quat c = gotComposed[i];
    const double scale = glm::length(glm::dvec4(qa[i].x, qa[i].y, qa[i].z, qa[i].w)) *
                         glm::length(glm::dvec4(qb[i].x, qb[i].y, qb[i].z, qb[i].w));
    for (int k = 0; k < 4; ++k) ASSERT_NEAR(c[k], wantComposed[i][k], 8 * eps * scale) << "compose, element " << i;
    // rotate by the composed quaternion the device computed: <= 8 eps |p| against double.
    const glm::dvec3 want = vkrot::ref::rotate(glm::dquat(c), glm::dvec3(points[i]));
    const double error = glm::length(glm::dvec3(glm::vec3(p.as<glm::vec4>()[i])) - want);
    const double bound = vkrot::bounds::kRotateEps * eps * glm::length(glm::dvec3(points[i]));
    ASSERT_LE(error, bound) << "rotate, point " << i;
    worstRotate = std::max(worstRotate, error / bound);
    // slerp on the device against the CPU reference on the same inputs: both within 4e-7 rad of
    // the exact slerp, so within twice that of each other.
    const glm::quat got = s.as<glm::quat>()[i], ref = wantSlerp[i];
    const double dot = std::abs(double(got.x) * ref.x + double(got.y) * ref.y + double(got.z) * ref.z + double(got.w) * ref.w);
    const double angle = 2 * std::acos(std::min(1.0, dot / (glm::length(glm::dquat(got)) * glm::length(glm::dquat(ref)))));
    ASSERT_LE(angle, 2 * 2 * vkrot::bounds::kSlerpAngle) << "slerp, element " << i;
    worstSlerp = std::max(worstSlerp, angle);
  }
  std::printf("chain of %zu: rotate max %.3f of the bound, slerp max %.3g rad vs the CPU reference\n", n,
              worstRotate, worstSlerp);
}

// A call larger than the (lowered) maxStorageBufferRange is split into chunks, each its own
// dispatch over its own range, with no barrier needed between them (in place, 0 messages).
TEST_F(Embed, LargeCallsAreChunked) {
  vkrot::EngineOptions options;
  options.maxStorageBufferRange = 4096;  // 256 xyzw points per dispatch
  vkrot::Engine engine(caller().external(), options);
  vkrot::Recorder recorder(engine);
  constexpr std::size_t n = 1000;
  const auto points = randomPoints(n, 9);
  auto p = caller().buffer(n * 16);
  std::memcpy(p.mapped, points.data(), n * 16);
  const glm::quat q = vkrot::ref::quatFromWxyz(0.1f, 0.9f, -0.2f, 0.3f);
  caller().begin();
  recorder.record(*caller().cmd, vkrot::op::Rotate{q, p.at(), p.at(), n});
  caller().submitAndWait();
  EXPECT_EQ(recorder.dispatches(), 4u);
  std::vector<glm::vec4> want(n);
  engine.rotate(q, points, want);
  expectBitsEqual(p.as<glm::vec4>(), want, "chunked rotate");
}

// The arguments the host-array methods reject are rejected here too, and so are bad buffer
// ranges; nothing is recorded by a rejected call.
TEST_F(Embed, InvalidCallsAreRejectedBeforeAnythingIsRecorded) {
  vkrot::Engine engine(caller().external());
  vkrot::Recorder recorder(engine);
  auto p = caller().buffer(64 * 16), q = caller().buffer(64 * 16);
  const glm::quat unit = vkrot::ref::quatFromWxyz(1.0f, 0.0f, 0.0f, 0.0f);
  const VkCommandBuffer cmd = *caller().cmd;
  auto rejects = [&](auto op, const char* words) {
    try {
      recorder.record(cmd, op);
      ADD_FAILURE() << "accepted; expected an error containing: " << words;
    } catch (const vkrot::Error& e) {
      EXPECT_EQ(e.kind(), vkrot::Error::Kind::InvalidArgument) << e.what();
      EXPECT_THAT(e.what(), HasSubstr(words));
    }
  };
  caller().begin();
  rejects(vkrot::op::Rotate{unit, p.at(4), p.at(4), 8}, "in.offset 4 is not a multiple of 16");
  rejects(vkrot::op::Rotate{unit, p.at(), p.at(), 1000}, "past the buffer");
  rejects(vkrot::op::Rotate{unit, {VK_NULL_HANDLE, 0}, p.at(), 8}, "in.buffer is VK_NULL_HANDLE");
  rejects(vkrot::op::Rotate{unit, p.at(0), p.at(16), 8}, "overlap partially");
  rejects(vkrot::op::Rotate{glm::quat(0, 0, 0, 0), p.at(), p.at(), 8}, "quaternion");
  rejects(vkrot::op::RotateEach{p.at(), q.at(), p.at(), 8}, "must not be the same");
  rejects(vkrot::op::Transform{vkrot::Pose{{1, 0, 0, 0}, {NAN, 0, 0}}, p.at(), p.at(), 8}, "transform");
  rejects(vkrot::op::Slerp{p.at(0), q.at(), q.at(), p.at(16), 8}, "overlap partially");
  EXPECT_EQ(recorder.dispatches(), 0u);
  caller().cmd.end();
}

// Recorder needs an engine on a device of the caller's; the external Engine checks its handles.
TEST_F(Embed, EnginesThatCannotRecordAndBadDevicesAreRejected) {
  vkrot::Engine cpu(cpuOptions());
  try {
    vkrot::Recorder recorder(cpu);
    ADD_FAILURE() << "a CPU engine was accepted";
  } catch (const vkrot::Error& e) {
    EXPECT_EQ(e.kind(), vkrot::Error::Kind::InvalidArgument);
    EXPECT_THAT(e.what(), HasSubstr("needs a Vulkan engine built on an external device"));
  }
  vkrot::EngineOptions ownOptions;
  ownOptions.backend = vkrot::Backend::Vulkan;
  ownOptions.pipelineCacheDir = "-";
  vkrot::Engine own(ownOptions);
  try {
    vkrot::Recorder recorder(own);
    ADD_FAILURE() << "an engine on vkrot's own device was accepted";
  } catch (const vkrot::Error& e) {
    EXPECT_EQ(e.kind(), vkrot::Error::Kind::InvalidArgument);
    EXPECT_THAT(e.what(), HasSubstr("on a device of vkrot's own"));
  }
  auto expectRejected = [&](vkrot::ExternalDevice device, vkrot::EngineOptions options, const std::string& words) {
    try {
      vkrot::Engine engine(device, options);
      ADD_FAILURE() << "accepted; expected: " << words;
    } catch (const vkrot::Error& e) {
      EXPECT_EQ(e.kind(), vkrot::Error::Kind::InvalidArgument) << e.what();
      EXPECT_THAT(e.what(), HasSubstr(words));
    }
  };
  auto good = caller().external();
  auto bad = good;
  bad.queueFamily = caller().families;
  expectRejected(bad, {}, "queueFamily " + std::to_string(caller().families) + " does not exist");
  bad = good;
  bad.queueIndex = 1000;
  expectRejected(bad, {}, "queueIndex 1000 does not exist");
  bad = good;
  bad.device = VK_NULL_HANDLE;
  expectRejected(bad, {}, "device is VK_NULL_HANDLE");
  expectRejected(good, cpuOptions(), "EngineOptions::backend");
  expectRejected(good, validationOptions(), "EngineOptions::validation does not apply");
  // The caller's device is still theirs and still works after a rejected and a real Engine.
  {
    vkrot::Engine engine(good);
    EXPECT_EQ(engine.backend(), vkrot::Backend::Vulkan);
    EXPECT_THAT(engine.describe(), HasSubstr("Vulkan: "));
  }
  auto p = caller().buffer(16);
  caller().begin();
  caller().submitAndWait();
}

// Two Engines on one device and queue of the caller's share it (one set of pipelines); one may
// go while the other goes on recording, and the caller's queue is still the caller's.
TEST_F(Embed, TwoEnginesOnOneCallersDevice) {
  constexpr std::size_t n = 300;
  const auto points = randomPoints(n, 11);
  auto p = caller().buffer(n * 16);
  std::memcpy(p.mapped, points.data(), n * 16);
  const glm::quat q = vkrot::ref::quatFromWxyz(0.6f, 0.0f, 0.8f, 0.0f);
  auto second = std::make_unique<vkrot::Engine>(caller().external());
  vkrot::Engine first(caller().external());
  {
    vkrot::Recorder recorder(*second);
    caller().begin();
    recorder.record(*caller().cmd, vkrot::op::Rotate{q, p.at(), p.at(), n});
    caller().submitAndWait();
  }
  second.reset();
  vkrot::Recorder recorder(first);
  caller().begin();
  caller().computeBarrier();  // after the first submission's writes, which this one rewrites
  recorder.record(*caller().cmd, vkrot::op::Rotate{q, p.at(), p.at(), n});
  caller().submitAndWait();
  std::vector<glm::vec4> once(n), twice(n);
  first.rotate(q, points, once);
  first.rotate(q, once, twice);
  expectBitsEqual(p.as<glm::vec4>(), twice, "rotated twice by two engines");
}
