#include "selftest/glsl_runner.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cstring>
#include <limits>

#include <vulkan/vulkan_raii.hpp>

#include "gpu/buffer.hpp"
#include "gpu/context.hpp"
#include "selftest_glsl.spv.h"
#include "selftest_interface.h"

namespace vkrot::selftest {

namespace st = selftest::iface;

struct GlslRunner::State {
  explicit State(const std::string& device) : context(contextOptions(device)) {}
  static gpu::ContextOptions contextOptions(const std::string& device) {
    gpu::ContextOptions o;
    o.device = device;
    return o;
  }

  gpu::Context context;
  vk::raii::DescriptorSetLayout setLayout{nullptr};
  vk::raii::PipelineLayout layout{nullptr};
  vk::raii::ShaderModule module{nullptr};
  vk::raii::Pipeline pipeline{nullptr};
  vk::raii::CommandPool pool{nullptr};
  vk::raii::CommandBuffer commands{nullptr};
  vk::raii::Fence fence{nullptr};
};

GlslRunner::GlslRunner(const std::string& device) : state_(std::make_unique<State>(device)) {
  const vk::raii::Device& dev = state_->context.device();
  std::array<vk::DescriptorSetLayoutBinding, 3> bindings{};
  for (std::uint32_t b = 0; b < bindings.size(); ++b) {
    bindings[b] = vk::DescriptorSetLayoutBinding(b, vk::DescriptorType::eStorageBuffer, 1,
                                                 vk::ShaderStageFlagBits::eCompute);
  }
  state_->setLayout = vk::raii::DescriptorSetLayout(dev, vk::DescriptorSetLayoutCreateInfo({}, bindings));
  const vk::PushConstantRange push(vk::ShaderStageFlagBits::eCompute, 0, sizeof(st::Push));
  const vk::DescriptorSetLayout setLayout = *state_->setLayout;
  state_->layout = vk::raii::PipelineLayout(dev, vk::PipelineLayoutCreateInfo({}, setLayout, push));
  state_->module = vk::raii::ShaderModule(
      dev, vk::ShaderModuleCreateInfo({}, sizeof(kSelftestGlslSpirv), kSelftestGlslSpirv));
  const vk::PipelineShaderStageCreateInfo stage({}, vk::ShaderStageFlagBits::eCompute, *state_->module, "main");
  state_->pipeline = vk::raii::Pipeline(dev, nullptr, vk::ComputePipelineCreateInfo({}, stage, *state_->layout));
  state_->pool = vk::raii::CommandPool(
      dev, vk::CommandPoolCreateInfo(vk::CommandPoolCreateFlagBits::eResetCommandBuffer,
                                     state_->context.queueFamily()));
  vk::raii::CommandBuffers buffers(dev, vk::CommandBufferAllocateInfo(*state_->pool, vk::CommandBufferLevel::ePrimary, 1));
  state_->commands = std::move(buffers.front());
  state_->fence = vk::raii::Fence(dev, vk::FenceCreateInfo());
}

GlslRunner::~GlslRunner() = default;

const DeviceInfo& GlslRunner::device() const { return state_->context.info(); }

std::vector<glm::vec4> GlslRunner::run(std::uint32_t func, std::span<const glm::vec4> inputs,
                                       std::span<const glm::vec2> keys, double& seconds) {
  const gpu::Context& context = state_->context;
  const vk::raii::Device& dev = context.device();
  const std::uint32_t count = static_cast<std::uint32_t>(inputs.size() / st::kStInputsPerCase);
  const vk::DeviceSize outBytes = std::max<vk::DeviceSize>(16, vk::DeviceSize(count) * st::kStOutputsPerCase * 16);
  const vk::DeviceSize inBytes = std::max<vk::DeviceSize>(16, inputs.size_bytes());
  const vk::DeviceSize keyBytes = std::max<vk::DeviceSize>(16, keys.size_bytes());
  gpu::Buffer out(context, outBytes), in(context, inBytes), keyBuffer(context, keyBytes);
  std::memcpy(in.mapped(), inputs.data(), inputs.size_bytes());
  in.flush(inBytes);
  if (!keys.empty()) std::memcpy(keyBuffer.mapped(), keys.data(), keys.size_bytes());
  keyBuffer.flush(keyBytes);

  const vk::DescriptorPoolSize size(vk::DescriptorType::eStorageBuffer, 3);
  vk::raii::DescriptorPool pool(dev, vk::DescriptorPoolCreateInfo(vk::DescriptorPoolCreateFlagBits::eFreeDescriptorSet, 1, size));
  const vk::DescriptorSetLayout setLayout = *state_->setLayout;
  vk::raii::DescriptorSets sets(dev, vk::DescriptorSetAllocateInfo(*pool, setLayout));
  const std::array<vk::DescriptorBufferInfo, 3> infos{vk::DescriptorBufferInfo(out.handle(), 0, outBytes),
                                                      vk::DescriptorBufferInfo(in.handle(), 0, inBytes),
                                                      vk::DescriptorBufferInfo(keyBuffer.handle(), 0, keyBytes)};
  std::array<vk::WriteDescriptorSet, 3> writes{};
  for (std::uint32_t b = 0; b < writes.size(); ++b) {
    writes[b] = vk::WriteDescriptorSet(*sets.front(), b, 0, vk::DescriptorType::eStorageBuffer, nullptr, infos[b]);
  }
  dev.updateDescriptorSets(writes, nullptr);

  const st::Push push{func, count, static_cast<std::uint32_t>(keys.size()), 0};
  vk::raii::CommandBuffer& cmd = state_->commands;  // raii: calls go through its dispatcher
  cmd.reset();
  cmd.begin(vk::CommandBufferBeginInfo(vk::CommandBufferUsageFlagBits::eSimultaneousUse));
  cmd.bindPipeline(vk::PipelineBindPoint::eCompute, *state_->pipeline);
  cmd.bindDescriptorSets(vk::PipelineBindPoint::eCompute, *state_->layout, 0, *sets.front(), nullptr);
  cmd.pushConstants<st::Push>(*state_->layout, vk::ShaderStageFlagBits::eCompute, 0, push);
  cmd.dispatch((count + st::kStWorkgroupSize - 1) / st::kStWorkgroupSize, 1, 1);
  // The shader's writes, made visible to the host's reads after the fence.
  const vk::MemoryBarrier toHost(vk::AccessFlagBits::eShaderWrite, vk::AccessFlagBits::eHostRead);
  cmd.pipelineBarrier(vk::PipelineStageFlagBits::eComputeShader, vk::PipelineStageFlagBits::eHost, {},
                      toHost, nullptr, nullptr);
  cmd.end();

  seconds = std::numeric_limits<double>::infinity();
  for (int round = 0; round < 3; ++round) {  // the first also compiles the pipeline on some drivers
    dev.resetFences(*state_->fence);
    const auto start = std::chrono::steady_clock::now();
    const vk::CommandBuffer handle = *cmd;
    context.queue().submit(vk::SubmitInfo(nullptr, nullptr, handle), *state_->fence);
    if (dev.waitForFences(*state_->fence, VK_TRUE, std::numeric_limits<std::uint64_t>::max()) !=
        vk::Result::eSuccess) {
      throw std::runtime_error("selftest: waiting for the device failed");
    }
    seconds = std::min(seconds, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  out.invalidate(outBytes);
  std::vector<glm::vec4> result(std::size_t(count) * st::kStOutputsPerCase);
  std::memcpy(result.data(), out.mapped(), result.size() * sizeof(glm::vec4));
  return result;
}

}  // namespace vkrot::selftest
