// The Vulkan back end as the engine sees it: run one kernel over host arrays, split into chunks
// that respect the device's limits, all recorded into one command buffer and submitted once.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>

#include "gpu/buffer.hpp"
#include "gpu/commands.hpp"
#include "gpu/context.hpp"
#include "gpu/kernel.hpp"

namespace vkrot::gpu {

struct RuntimeOptions {
  ContextOptions context;
  std::uint64_t maxStorageBufferRange = 0;  // 0: the device's limit
  std::uint32_t maxWorkGroupCount = 0;      // 0: the device's limit
  std::uint32_t workgroupSize = 0;          // 0: iface::kDefaultWorkgroupSize
};

// One host array bound to a kernel binding.
struct HostArray {
  const void* read = nullptr;  // inputs: the data to upload
  void* write = nullptr;       // the output binding: where results go (may equal an input's read)
  std::uint32_t elementBytes = 0;
};

struct Dispatch {
  KernelId kernel{};
  std::uint32_t pointStride = 4;  // the kSpecPointStride specialization (3 or 4)
  iface::PushConstants push{};    // count is filled in per chunk
  std::size_t count = 0;          // elements
  // Index iface::kBindingOut is the output; the rest are inputs, as the kernel's spec says.
  std::array<HostArray, iface::kMaxBindings> arrays{};
};

class Runtime {
 public:
  explicit Runtime(const RuntimeOptions& options);

  const DeviceInfo& info() const { return context_.info(); }
  const Context& context() const { return context_; }

  // Uploads the inputs, runs the kernel over all elements, downloads the output. An output
  // whose `write` equals an input's `read` shares that input's device buffer (in place).
  // Throws Error(Kind::Vulkan) on device failure; after VK_ERROR_DEVICE_LOST every later call
  // fails at once.
  void run(const Dispatch& dispatch);

  // Elements per chunk for a dispatch whose bindings have these element sizes (for tests).
  std::size_t chunkElements(const Dispatch& dispatch) const;

 private:
  const Kernel& kernel(KernelId id, std::uint32_t stride);
  void runChecked(const Dispatch& dispatch);

  Context context_;
  std::uint64_t maxRange_;
  std::uint32_t maxGroups_;
  std::uint32_t workgroupSize_;
  vk::raii::PipelineCache cache_;
  std::map<std::pair<KernelId, std::uint32_t>, Kernel> kernels_;
  std::array<BufferSlot, iface::kMaxBindings> slots_;
  Commands commands_;
  bool lost_ = false;
};

}  // namespace vkrot::gpu
