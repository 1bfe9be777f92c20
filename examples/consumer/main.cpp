// A downstream program on an installed (or add_subdirectory'd) vkrot, checking both products it
// consumes against vkrot's double-precision reference:
//   1. the C++ library: a vkrot::Engine on the Vulkan device vkrot picks (lavapipe in CI)
//      rotates 100 003 points in place;
//   2. the GLSL library: this project's own compute shader (rotate_and_slerp.comp, which
//      includes "vkrot/quat.glsl" and was compiled by vkrot_add_shaders) runs on the same device
//      through this program's own Vulkan code.
// Each result is held to the bound vkrot documents (vkrot/bounds.hpp). Exit 0 only when every
// element is within it; the worst error over its bound is printed for each part.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <vulkan/vulkan_raii.hpp>

#include "rotate_and_slerp.spv.h"
#include "vkrot/bounds.hpp"
#include "vkrot/engine.hpp"
#include "vkrot/reference.hpp"

namespace {

constexpr std::uint32_t kCount = 100'003;  // not a multiple of the workgroup size
using vkrot::bounds::kEps;

struct Inputs {
  std::vector<glm::quat> q;  // x, y, z, w
  std::vector<glm::vec4> p;  // xyz, w = 0
};

Inputs makeInputs() {
  std::mt19937 rng(20261217);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f), scale(-100.0f, 100.0f);
  Inputs in;
  for (std::uint32_t i = 0; i < kCount; ++i) {
    in.q.push_back(vkrot::ref::quatFromXyzw(u(rng), u(rng), u(rng), u(rng) + 1.5f));
    in.p.emplace_back(scale(rng), scale(rng), scale(rng), 0.0f);
  }
  return in;
}

// |got - R p| / (8 eps |p|), R = q normalised in double.
double rotateError(const glm::quat& q, const glm::vec3& p, const glm::vec3& got) {
  const glm::dquat qd = vkrot::ref::quatFromXyzw<double>(q.x, q.y, q.z, q.w);
  const glm::dvec3 exact = vkrot::ref::rotate(qd, glm::dvec3(p));
  const double bound = vkrot::bounds::kRotateEps * kEps * glm::length(glm::dvec3(p));
  return glm::length(glm::dvec3(got) - exact) / bound;
}

// Part 1: the C++ library.
double checkEngine(const Inputs& in) {
  vkrot::EngineOptions options;
  options.backend = vkrot::Backend::Vulkan;
  vkrot::Engine engine(options);
  std::printf("engine: %s\n", engine.describe().c_str());
  std::vector<glm::vec3> points(kCount);
  for (std::uint32_t i = 0; i < kCount; ++i) points[i] = glm::vec3(in.p[i]);
  const std::vector<glm::vec3> original = points;
  engine.rotate(std::span<const glm::quat>(in.q), points);
  double worst = 0;
  for (std::uint32_t i = 0; i < kCount; ++i) worst = std::max(worst, rotateError(in.q[i], original[i], points[i]));
  return worst;
}

std::uint32_t memoryType(const vk::raii::PhysicalDevice& gpu, std::uint32_t allowed) {
  const auto flags = vk::MemoryPropertyFlagBits::eHostVisible | vk::MemoryPropertyFlagBits::eHostCoherent;
  const auto memory = gpu.getMemoryProperties();
  for (std::uint32_t i = 0; i < memory.memoryTypeCount; ++i) {
    if ((allowed & (1u << i)) && (memory.memoryTypes[i].propertyFlags & flags) == flags) return i;
  }
  throw std::runtime_error("no host-visible, host-coherent memory type");
}

struct HostBuffer {
  vk::raii::Buffer buffer;
  vk::raii::DeviceMemory memory;
  void* data;
};

HostBuffer makeBuffer(const vk::raii::Device& device, const vk::raii::PhysicalDevice& gpu, vk::DeviceSize bytes) {
  vk::raii::Buffer buffer(device, vk::BufferCreateInfo({}, bytes, vk::BufferUsageFlagBits::eStorageBuffer));
  const auto needs = buffer.getMemoryRequirements();
  vk::raii::DeviceMemory memory(device, vk::MemoryAllocateInfo(needs.size, memoryType(gpu, needs.memoryTypeBits)));
  buffer.bindMemory(*memory, 0);
  void* data = memory.mapMemory(0, bytes);
  return {std::move(buffer), std::move(memory), data};
}

// Part 2: the GLSL library, in this program's own shader, on the device vkrot chose.
double checkShader(const Inputs& in) {
  std::string name;
  for (const auto& d : vkrot::listDevices()) {
    if (d.chosen) name = d.name;
  }
  vk::raii::Context context;
  const vk::ApplicationInfo app("vkrot consumer", 1, nullptr, 0, VK_API_VERSION_1_1);
  vk::raii::Instance instance(context, vk::InstanceCreateInfo({}, &app));
  vk::raii::PhysicalDevices gpus(instance);
  auto chosen = std::find_if(gpus.begin(), gpus.end(), [&](const vk::raii::PhysicalDevice& g) {
    return name == g.getProperties().deviceName.data();
  });
  if (chosen == gpus.end()) throw std::runtime_error("the device vkrot chose ('" + name + "') is not listed");
  const vk::raii::PhysicalDevice& gpu = *chosen;
  std::printf("shader: %s\n", gpu.getProperties().deviceName.data());
  const auto families = gpu.getQueueFamilyProperties();
  std::uint32_t family = 0;
  while (family < families.size() && !(families[family].queueFlags & vk::QueueFlagBits::eCompute)) ++family;
  if (family == families.size()) throw std::runtime_error("no compute queue");
  const float priority = 1.0f;
  const vk::DeviceQueueCreateInfo queueInfo({}, family, 1, &priority);
  vk::raii::Device device(gpu, vk::DeviceCreateInfo({}, queueInfo));
  vk::raii::Queue queue(device, family, 0);

  const vk::DeviceSize bytes = kCount * sizeof(glm::vec4);
  std::vector<HostBuffer> buffers;
  for (int b = 0; b < 4; ++b) buffers.push_back(makeBuffer(device, gpu, bytes));
  std::memcpy(buffers[0].data, in.q.data(), bytes);
  std::memcpy(buffers[1].data, in.p.data(), bytes);

  std::vector<vk::DescriptorSetLayoutBinding> bindings;
  for (std::uint32_t b = 0; b < 4; ++b) {
    bindings.emplace_back(b, vk::DescriptorType::eStorageBuffer, 1, vk::ShaderStageFlagBits::eCompute);
  }
  vk::raii::DescriptorSetLayout setLayout(device, vk::DescriptorSetLayoutCreateInfo({}, bindings));
  const vk::PushConstantRange push(vk::ShaderStageFlagBits::eCompute, 0, sizeof(std::uint32_t));
  vk::raii::PipelineLayout layout(device, vk::PipelineLayoutCreateInfo({}, *setLayout, push));
  vk::raii::ShaderModule module(device, vk::ShaderModuleCreateInfo({}, sizeof(kRotateAndSlerpSpirv), kRotateAndSlerpSpirv));
  const vk::PipelineShaderStageCreateInfo stage({}, vk::ShaderStageFlagBits::eCompute, *module, "main");
  vk::raii::Pipeline pipeline(device, nullptr, vk::ComputePipelineCreateInfo({}, stage, *layout));
  const vk::DescriptorPoolSize poolSize(vk::DescriptorType::eStorageBuffer, 4);
  vk::raii::DescriptorPool pool(device, vk::DescriptorPoolCreateInfo(vk::DescriptorPoolCreateFlagBits::eFreeDescriptorSet, 1, poolSize));
  vk::raii::DescriptorSets sets(device, vk::DescriptorSetAllocateInfo(*pool, *setLayout));
  std::vector<vk::DescriptorBufferInfo> infos;
  for (const auto& b : buffers) infos.emplace_back(*b.buffer, 0, bytes);
  std::vector<vk::WriteDescriptorSet> writes;
  for (std::uint32_t b = 0; b < 4; ++b) {
    writes.emplace_back(*sets[0], b, 0, 1, vk::DescriptorType::eStorageBuffer, nullptr, &infos[b]);
  }
  device.updateDescriptorSets(writes, nullptr);

  vk::raii::CommandPool commandPool(device, vk::CommandPoolCreateInfo({}, family));
  vk::raii::CommandBuffers cmds(device, vk::CommandBufferAllocateInfo(*commandPool, vk::CommandBufferLevel::ePrimary, 1));
  const vk::raii::CommandBuffer& cmd = cmds[0];
  cmd.begin(vk::CommandBufferBeginInfo(vk::CommandBufferUsageFlagBits::eOneTimeSubmit));
  cmd.bindPipeline(vk::PipelineBindPoint::eCompute, *pipeline);
  cmd.bindDescriptorSets(vk::PipelineBindPoint::eCompute, *layout, 0, *sets[0], nullptr);
  cmd.pushConstants<std::uint32_t>(*layout, vk::ShaderStageFlagBits::eCompute, 0, kCount);
  cmd.dispatch((kCount + 63) / 64, 1, 1);
  const vk::MemoryBarrier toHost(vk::AccessFlagBits::eShaderWrite, vk::AccessFlagBits::eHostRead);
  cmd.pipelineBarrier(vk::PipelineStageFlagBits::eComputeShader, vk::PipelineStageFlagBits::eHost, {}, toHost, nullptr, nullptr);
  cmd.end();
  vk::raii::Fence fence(device, vk::FenceCreateInfo());
  queue.submit(vk::SubmitInfo({}, {}, *cmd), *fence);
  if (device.waitForFences(*fence, VK_TRUE, 60'000'000'000ull) != vk::Result::eSuccess) {
    throw std::runtime_error("the shader did not finish within 60 s");
  }

  const auto* points = static_cast<const glm::vec4*>(buffers[2].data);
  const auto* quats = static_cast<const glm::quat*>(buffers[3].data);
  double worst = 0;
  for (std::uint32_t i = 0; i < kCount; ++i) {
    worst = std::max(worst, rotateError(in.q[i], glm::vec3(in.p[i]), glm::vec3(points[i])));
    // slerp: the angle between the result and the double slerp of the same inputs, and its norm.
    const glm::quat& a = in.q[i];
    const glm::quat& b = in.q[(i + 1) % kCount];
    const glm::dquat exact = vkrot::ref::slerp(vkrot::ref::quatFromXyzw<double>(a.x, a.y, a.z, a.w),
                                               vkrot::ref::quatFromXyzw<double>(b.x, b.y, b.z, b.w), 0.3);
    const glm::dquat got = vkrot::ref::quatFromXyzw<double>(quats[i].x, quats[i].y, quats[i].z, quats[i].w);
    const double norm = glm::length(got);
    const double angle = std::atan2(glm::length(got / norm - exact), glm::length(got / norm + exact)) * 2.0;
    worst = std::max({worst, angle / vkrot::bounds::kSlerpAngle,
                      std::abs(norm - 1.0) / (vkrot::bounds::kSlerpNormEps * kEps)});
  }
  return worst;
}

}  // namespace

int main() {
  try {
    const Inputs in = makeInputs();
    const double engine = checkEngine(in);
    std::printf("engine rotate: worst error %.3f of the bound\n", engine);
    const double shader = checkShader(in);
    std::printf("own shader on vkrot/quat.glsl (rotate, slerp): worst error %.3f of the bound\n", shader);
    if (!(engine <= 1.0) || !(shader <= 1.0)) {
      std::fprintf(stderr, "FAILED: a result is beyond vkrot's documented bound\n");
      return 1;
    }
    std::printf("OK\n");
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vkrot_consumer: %s\n", e.what());
    return 1;
  }
}
