// Command recording and submission: one command buffer, one submit and one fence wait per call.
#pragma once

#include <cstdint>

#include <vulkan/vulkan_raii.hpp>

#include "gpu/context.hpp"
#include "gpu/kernel.hpp"

namespace vkrot::gpu {

// Reused from call to call: the pool, command buffer and fence are made once, the descriptor
// pool grows to the largest number of chunks seen.
class Commands {
 public:
  explicit Commands(const Context& context);

  // Starts a call that will record up to `sets` dispatches (resets the previous call's state).
  void begin(std::uint32_t sets);
  // A descriptor set for `kernel` whose bindings point at the given buffer ranges.
  void dispatch(const Kernel& kernel, std::span<const vk::DescriptorBufferInfo> buffers,
                const iface::PushConstants& push, std::uint32_t groups);
  // Ends recording, submits once and waits for the device to finish.
  void submitAndWait();

 private:
  const Context* context_;
  vk::raii::CommandPool pool_;
  vk::raii::CommandBuffer commands_{nullptr};
  vk::raii::Fence fence_;
  vk::raii::DescriptorPool descriptors_{nullptr};
  std::uint32_t descriptorCapacity_ = 0;  // sets in descriptors_
};

}  // namespace vkrot::gpu
