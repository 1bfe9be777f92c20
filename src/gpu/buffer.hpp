// Device buffers: host-visible (mapped), device-local, or imported from the caller's memory.
#pragma once

#include <cstddef>
#include <optional>
#include <vector>

#include <vulkan/vulkan_raii.hpp>

#include "gpu/context.hpp"

namespace vkrot::gpu {

enum class MemoryKind {
  HostVisible,  // persistently mapped; prefers coherent + cached memory (fast reads back)
  DeviceLocal,  // prefers memory the host cannot see (a discrete GPU's own memory)
};

// A buffer with every usage vkrot needs (kBufferUsage) and its own memory.
class Buffer {
 public:
  // Throws Error(Kind::Vulkan) when no memory type fits; allocation failures propagate as
  // vk::SystemError (and can be injected at FaultPoint::AllocateMemory).
  Buffer(const Context& context, vk::DeviceSize bytes, MemoryKind kind = MemoryKind::HostVisible);

  // The buffer *is* the host memory [host, host + bytes) (VK_EXT_external_memory_host): both
  // must be multiples of context.hostImportAlignment(). nullopt when the device refuses it, or
  // offers only non-coherent memory for it (the caller then copies instead). The memory must
  // stay allocated for the lifetime of the returned buffer.
  static std::optional<Buffer> importHost(const Context& context, void* host, vk::DeviceSize bytes);

  vk::Buffer handle() const { return *buffer_; }
  vk::DeviceSize size() const { return size_; }
  std::byte* mapped() const { return mapped_; }  // nullptr unless HostVisible
  // Makes host writes of [0, bytes) visible to the device / device writes visible to the host
  // (HostVisible only; no-ops when the memory is coherent).
  void flush(vk::DeviceSize bytes) const;
  void invalidate(vk::DeviceSize bytes) const;

 private:
  Buffer(const Context& context, vk::DeviceSize bytes, void* importFrom);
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

// Buffers for one binding slot, reused from call to call: `segments` buffers of at least
// `bytes` each; they grow, and are dropped by release().
class BufferSlot {
 public:
  // Ensures there are at least `segments` buffers of at least `bytes` each, growing by 1.5x but
  // never past `limit` (the largest buffer the device allows; a request above it is the
  // caller's error). Returns true when a buffer was (re)allocated, i.e. handles seen before may
  // have been destroyed.
  bool reserve(const Context& context, std::size_t segments, vk::DeviceSize bytes,
               MemoryKind kind = MemoryKind::HostVisible,
               vk::DeviceSize limit = ~vk::DeviceSize(0));
  const Buffer& segment(std::size_t i) const { return buffers_[i]; }
  // Bytes held.
  vk::DeviceSize bytes() const;
  // Frees every buffer.
  void release() { buffers_.clear(); }

 private:
  std::vector<Buffer> buffers_;
};

}  // namespace vkrot::gpu
