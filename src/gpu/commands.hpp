// Command recording: one command buffer and its fence per call (submitted by SharedDevice).
#pragma once

#include <cstdint>
#include <vector>

#include <vulkan/vulkan_raii.hpp>

#include "gpu/context.hpp"
#include "gpu/kernel.hpp"

namespace vkrot::gpu {

// Reused from call to call: the pool, command buffer, fence and events are made once (events
// grow to the most a call has needed).
class Commands {
 public:
  explicit Commands(const Context& context);

  // Starts recording a call (resets the previous call's command buffer).
  void begin();
  // Binds `kernel` with `set` and its push constants, and dispatches `groups` workgroups.
  // Multi-call kernels push nothing (their headers are in the call table).
  void dispatch(const Kernel& kernel, vk::DescriptorSet set, const PushBlock& push,
                std::uint32_t groups);
  void copy(vk::Buffer src, vk::DeviceSize srcOffset, vk::Buffer dst, vk::DeviceSize dstOffset,
            vk::DeviceSize bytes);
  // Events 0 .. n-1 of this call, unsignalled (reset on the host: the previous call is done).
  void prepareEvents(std::size_t n);
  void setEvent(std::size_t event, vk::PipelineStageFlags stage);
  // Waits for `event`; `memory` makes writes before it visible to the accesses after it.
  void waitEvent(std::size_t event, vk::PipelineStageFlags src, vk::PipelineStageFlags dst,
                 const vk::MemoryBarrier& memory);
  void barrier(vk::PipelineStageFlags src, vk::PipelineStageFlags dst, const vk::MemoryBarrier& memory);
  // Ends recording with a barrier that makes the device's writes (shader or transfer) visible
  // to the host after the fence; returns the command buffer to submit (SharedDevice).
  vk::CommandBuffer finish();
  // The fence of this command buffer's submission.
  const vk::raii::Fence& fence() const { return fence_; }
  // finish(), then submits directly on the context's queue and waits. Not for concurrent use
  // with other submissions to the queue (bench/vk_probe and vkrot_bench only).
  void submitAndWait();
  // Submits an empty command buffer and waits: the floor of any call (bench/vk_probe).
  void submitEmptyAndWait();

 private:
  void submit(bool end);

  const Context* context_;
  vk::raii::CommandPool pool_;
  vk::raii::CommandBuffer commands_{nullptr};
  vk::raii::Fence fence_;
  std::vector<vk::raii::Event> events_;
  const Kernel* bound_ = nullptr;  // pipeline bound in this call
};

}  // namespace vkrot::gpu
