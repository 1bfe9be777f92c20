#include "gpu/commands.hpp"

#include <cstddef>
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

void Commands::begin() {
  commands_.reset();
  commands_.begin(vk::CommandBufferBeginInfo(vk::CommandBufferUsageFlagBits::eOneTimeSubmit));
  bound_ = nullptr;
}

void Commands::dispatch(const Kernel& kernel, vk::DescriptorSet set,
                        const PushBlock& push, std::uint32_t groups) {
  if (bound_ != &kernel) {
    commands_.bindPipeline(vk::PipelineBindPoint::eCompute, *kernel.pipeline());
    bound_ = &kernel;
  }
  commands_.bindDescriptorSets(vk::PipelineBindPoint::eCompute, *kernel.layout(), 0, set, nullptr);
  if (kernel.pushBytes() > 0) {
    // The header, then the parameters: PushBlock keeps them contiguous (static_assert below).
    static_assert(offsetof(PushBlock, params) == sizeof(iface::CallHeader));
    commands_.pushConstants<std::byte>(
        *kernel.layout(), vk::ShaderStageFlagBits::eCompute, 0,
        vk::ArrayProxy<const std::byte>(kernel.pushBytes(), reinterpret_cast<const std::byte*>(&push)));
  }
  // Chunks touch disjoint ranges, so dispatches need no barriers between them.
  commands_.dispatch(groups, 1, 1);
}

void Commands::copy(vk::Buffer src, vk::DeviceSize srcOffset, vk::Buffer dst,
                    vk::DeviceSize dstOffset, vk::DeviceSize bytes) {
  commands_.copyBuffer(src, dst, vk::BufferCopy(srcOffset, dstOffset, bytes));
}

void Commands::prepareEvents(std::size_t n) {
  while (events_.size() < n) events_.emplace_back(context_->device(), vk::EventCreateInfo());
  for (std::size_t i = 0; i < n; ++i) events_[i].reset();
}

void Commands::setEvent(std::size_t event, vk::PipelineStageFlags stage) {
  commands_.setEvent(*events_[event], stage);
}

void Commands::waitEvent(std::size_t event, vk::PipelineStageFlags src, vk::PipelineStageFlags dst,
                         const vk::MemoryBarrier& memory) {
  commands_.waitEvents(*events_[event], src, dst, memory, nullptr, nullptr);
}

void Commands::barrier(vk::PipelineStageFlags src, vk::PipelineStageFlags dst,
                       const vk::MemoryBarrier& memory) {
  commands_.pipelineBarrier(src, dst, {}, memory, nullptr, nullptr);
}

vk::CommandBuffer Commands::finish() {
  // The host reads the results after the fence: make the device's writes visible to host reads.
  using S = vk::PipelineStageFlagBits;
  using A = vk::AccessFlagBits;
  const vk::MemoryBarrier toHost(A::eShaderWrite | A::eTransferWrite, A::eHostRead);
  commands_.pipelineBarrier(S::eComputeShader | S::eTransfer, S::eHost, {}, toHost, nullptr, nullptr);
  commands_.end();
  return *commands_;
}

void Commands::submitAndWait() {
  (void)finish();
  submit(false);
}

void Commands::submitEmptyAndWait() {
  commands_.reset();
  commands_.begin(vk::CommandBufferBeginInfo(vk::CommandBufferUsageFlagBits::eOneTimeSubmit));
  submit(true);
}

void Commands::submit(bool end) {
  if (end) commands_.end();
  context_->device().resetFences(*fence_);
  const vk::CommandBuffer buffer = *commands_;
  // Host writes to mapped (or imported) memory made before vkQueueSubmit are visible to the
  // device without a barrier (the submission's implicit host-write ordering).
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
