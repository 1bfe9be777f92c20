#include "gpu/commands.hpp"

#include <algorithm>
#include <array>
#include <limits>

#include "gpu/vk_error.hpp"

namespace vkrot::gpu {

Commands::Commands(const Context& context)
    : context_(&context),
      pool_(context.device(), vk::CommandPoolCreateInfo(
                                  vk::CommandPoolCreateFlagBits::eResetCommandBuffer,
                                  context.queueFamily())),
      fence_(context.device(), vk::FenceCreateInfo()) {
  vk::raii::CommandBuffers buffers(context.device(), vk::CommandBufferAllocateInfo(
                                                         *pool_, vk::CommandBufferLevel::ePrimary, 1));
  commands_ = std::move(buffers.front());
}

void Commands::begin(std::uint32_t sets) {
  sets = std::max<std::uint32_t>(sets, 1);
  if (sets > descriptorCapacity_) {
    const std::uint32_t capacity = std::max(sets, descriptorCapacity_ * 2);
    const vk::DescriptorPoolSize size(vk::DescriptorType::eStorageBuffer,
                                      capacity * iface::kMaxBindings);
    descriptors_ = nullptr;  // the old pool's sets are no longer referenced by any command
    descriptors_ = vk::raii::DescriptorPool(
        context_->device(), vk::DescriptorPoolCreateInfo({}, capacity, size));
    descriptorCapacity_ = capacity;
  } else {
    descriptors_.reset();
  }
  commands_.reset();
  commands_.begin(vk::CommandBufferBeginInfo(vk::CommandBufferUsageFlagBits::eOneTimeSubmit));
}

void Commands::dispatch(const Kernel& kernel, std::span<const vk::DescriptorBufferInfo> buffers,
                        const iface::PushConstants& push, std::uint32_t groups) {
  const vk::DescriptorSetLayout layout = *kernel.setLayout();
  const vk::DescriptorSetAllocateInfo allocate(*descriptors_, layout);
  // Sets are freed all at once by the pool reset in begin(); not owned individually.
  const vk::DescriptorSet set =
      (*context_->device()).allocateDescriptorSets(allocate, *context_->device().getDispatcher()).front();
  std::array<vk::WriteDescriptorSet, iface::kMaxBindings> writes;
  for (std::uint32_t b = 0; b < kernel.bindings(); ++b) {
    writes[b] = vk::WriteDescriptorSet(set, b, 0, 1, vk::DescriptorType::eStorageBuffer, nullptr,
                                       &buffers[b]);
  }
  context_->device().updateDescriptorSets(
      vk::ArrayProxy<const vk::WriteDescriptorSet>(kernel.bindings(), writes.data()), nullptr);
  commands_.bindPipeline(vk::PipelineBindPoint::eCompute, *kernel.pipeline());
  commands_.bindDescriptorSets(vk::PipelineBindPoint::eCompute, *kernel.layout(), 0, set, nullptr);
  commands_.pushConstants<iface::PushConstants>(*kernel.layout(), vk::ShaderStageFlagBits::eCompute,
                                                0, push);
  // Chunks touch disjoint ranges, so dispatches need no barriers between them.
  commands_.dispatch(groups, 1, 1);
}

void Commands::submitAndWait() {
  // The host reads the results after the fence: make the shader writes visible to host reads.
  const vk::MemoryBarrier toHost(vk::AccessFlagBits::eShaderWrite, vk::AccessFlagBits::eHostRead);
  commands_.pipelineBarrier(vk::PipelineStageFlagBits::eComputeShader,
                            vk::PipelineStageFlagBits::eHost, {}, toHost, nullptr, nullptr);
  commands_.end();
  context_->device().resetFences(*fence_);
  const vk::CommandBuffer buffer = *commands_;
  // Host writes to mapped memory made before vkQueueSubmit are visible to the device without a
  // barrier (the submission's implicit host-write ordering).
  checkFault(FaultPoint::Submit);
  context_->queue().submit(vk::SubmitInfo({}, {}, buffer), *fence_);
  const auto result =
      context_->device().waitForFences(*fence_, VK_TRUE, std::numeric_limits<std::uint64_t>::max());
  checkFault(FaultPoint::Wait);  // after the real wait, so nothing is left in flight
  if (result != vk::Result::eSuccess) {
    throw Error(Error::Kind::Vulkan, describeFailure("waiting for the device", result),
                static_cast<std::int32_t>(result));
  }
}

}  // namespace vkrot::gpu
