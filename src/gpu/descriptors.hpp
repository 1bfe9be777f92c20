// Descriptor sets (and the texel-buffer views some kernels read), reused from call to call.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <span>
#include <vector>

#include <vulkan/vulkan_raii.hpp>

#include "gpu/context.hpp"
#include "gpu/kernel.hpp"

namespace vkrot::gpu {

// Most storage ranges in one set: kMaxBindings, and a multi-call kernel's two tables.
inline constexpr std::uint32_t kMaxDescriptorRanges = iface::kMaxBindings + 2;

// A range of a buffer bound to one storage binding.
struct BufferRange {
  vk::Buffer buffer;
  vk::DeviceSize offset = 0;
  vk::DeviceSize size = 0;
};

// Hands out descriptor sets for a kernel over given buffer ranges. A set over buffers that
// persist from call to call is kept and found again when the same kernel, buffers and ranges
// recur (no allocation, no vkUpdateDescriptorSets); sets over buffers that live for one call only
// (imported host memory) come from a pool that is reset when the next call begins.
class Descriptors {
 public:
  explicit Descriptors(const Context& context);

  // The previous call has finished: its one-call sets and views are released.
  void beginCall();
  // Drops every kept set: a buffer they refer to is about to be, or has been, destroyed.
  void forget();

  // A set for `kernel` with storage binding b over ranges[b], and texel input t over the same
  // range as storage binding kBindingIn0 + t; a multi-call kernel's call table and group table
  // follow its bindings in `ranges`. `keep`: the buffers persist (the set is cached).
  vk::DescriptorSet set(const Kernel& kernel, std::span<const BufferRange> ranges, bool keep);

  // Sets written (vkUpdateDescriptorSets) since construction; for tests and the probe.
  std::uint64_t writes() const { return writes_; }

 private:
  struct Key {
    const Kernel* kernel;
    std::array<std::uint64_t, 3 * kMaxDescriptorRanges> ranges;  // handle, offset, size per binding
    auto operator<=>(const Key&) const = default;
  };
  struct Kept {
    vk::DescriptorSet set;
    std::vector<vk::raii::BufferView> views;
  };

  vk::DescriptorSet write(const Kernel& kernel, std::span<const BufferRange> ranges,
                          const vk::raii::DescriptorPool& pool,
                          std::vector<vk::raii::BufferView>& views);
  void growCallPool();

  const Context* context_;
  vk::raii::DescriptorPool keptPool_{nullptr};
  std::map<Key, Kept> kept_;
  vk::raii::DescriptorPool callPool_{nullptr};
  std::uint32_t callCapacity_ = 0;  // sets callPool_ holds
  std::uint32_t callUsed_ = 0;
  std::uint32_t keptThisCall_ = 0;
  std::vector<vk::raii::DescriptorPool> retired_;  // full one-call pools of the current call
  std::vector<vk::raii::BufferView> callViews_;
  std::uint64_t writes_ = 0;
};

}  // namespace vkrot::gpu
