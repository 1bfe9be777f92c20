// Host-visible storage buffers that the kernels read and write directly.
#pragma once

#include <cstddef>
#include <vector>

#include <vulkan/vulkan_raii.hpp>

#include "gpu/context.hpp"

namespace vkrot::gpu {

// A storage buffer in host-visible memory, persistently mapped. Prefers coherent + cached
// memory (fast reads back on the host); flush()/invalidate() are no-ops when it is coherent.
class Buffer {
 public:
  // Throws Error(Kind::Vulkan) when the memory cannot be had.
  Buffer(const Context& context, vk::DeviceSize bytes);

  vk::Buffer handle() const { return *buffer_; }
  vk::DeviceSize size() const { return size_; }
  std::byte* mapped() const { return mapped_; }
  // Makes host writes of [0, bytes) visible to the device / device writes visible to the host.
  void flush(vk::DeviceSize bytes) const;
  void invalidate(vk::DeviceSize bytes) const;

 private:
  void syncRange(vk::DeviceSize bytes, bool toDevice) const;

  const vk::raii::Device* device_;
  vk::DeviceSize size_;
  vk::DeviceSize allocationSize_ = 0;
  vk::DeviceSize atom_;
  bool coherent_ = true;
  // The memory is declared before the buffer bound to it so that the buffer is destroyed first.
  vk::raii::DeviceMemory memory_{nullptr};
  vk::raii::Buffer buffer_{nullptr};
  std::byte* mapped_ = nullptr;  // unmapped when memory_ is freed
};

// Grow-only buffers for one binding slot, reused from call to call: `segments` buffers of at
// least `bytes` each.
class BufferSlot {
 public:
  // Ensures there are at least `segments` buffers of at least `bytes` each.
  void reserve(const Context& context, std::size_t segments, vk::DeviceSize bytes);
  const Buffer& segment(std::size_t i) const { return buffers_[i]; }

 private:
  std::vector<Buffer> buffers_;
};

}  // namespace vkrot::gpu
