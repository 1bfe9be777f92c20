// The Vulkan back end as the engine sees it: run one kernel over host arrays, split into chunks
// that respect the device's limits, all recorded into one command buffer and submitted once.
//
// How the data reaches the kernels depends on the device:
//   * CPU devices and integrated GPUs (memory shared with the host): the kernels read and write
//     the caller's arrays in place, imported with VK_EXT_external_memory_host where the device
//     can; otherwise through persistently mapped host-visible buffers (one memcpy in, one out).
//   * Discrete GPUs (or RuntimeOptions::forceStaging): host-visible staging (or the imported
//     arrays) -> vkCmdCopyBuffer into a ring of device-local buffers -> kernel -> copy back, with
//     the copies of one chunk overlapping the kernel of the next (events, one queue).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "gpu/buffer.hpp"
#include "gpu/commands.hpp"
#include "gpu/context.hpp"
#include "gpu/descriptors.hpp"
#include "gpu/kernel.hpp"
#include "gpu/pipeline_cache.hpp"

namespace vkrot::gpu {

struct RuntimeOptions {
  ContextOptions context;
  std::uint64_t maxStorageBufferRange = 0;  // 0: the device's limit
  std::uint32_t maxWorkGroupCount = 0;      // 0: the device's limit
  std::uint32_t workgroupSize = 0;          // 0: each variant's own (64 plain, 256 CPU-tuned)
  std::string pipelineCacheDir;             // see PipelineCache; "-": no file
  bool forcePlainKernels = false;           // never the device-specific variants
  bool forceStaging = false;                // the discrete-GPU path, on any device
  bool hostImport = true;                   // import the caller's memory where possible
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

// What the last run() did (tests, bench/vk_probe).
struct CallInfo {
  const char* variant = "";          // the kernel variant of the main dispatches
  bool staged = false;               // device-local copies (discrete-GPU path)
  std::uint32_t importedArrays = 0;  // host arrays used in place (imported), not copied
  std::uint32_t chunks = 0;
  std::uint32_t dispatches = 0;
  std::uint32_t descriptorWrites = 0;  // descriptor sets written (0: all found again)
};

class Runtime {
 public:
  explicit Runtime(const RuntimeOptions& options);

  const DeviceInfo& info() const { return context_.info(); }
  const Context& context() const { return context_; }
  DeviceClass deviceClass() const { return deviceClass_; }
  const PipelineCache& pipelineCache() const { return cache_; }

  // Runs the kernel over all elements: inputs to the device, kernel, output back. An output
  // whose `write` equals an input's `read` is computed in place. Throws Error(Kind::Vulkan) on
  // device failure; after VK_ERROR_DEVICE_LOST every later call fails at once.
  void run(const Dispatch& dispatch);
  const CallInfo& lastCall() const { return last_; }

  // Elements per chunk for a dispatch (for tests).
  std::size_t chunkElements(const Dispatch& dispatch) const;

 private:
  struct Plan;
  struct Source;

  const KernelVariant& variant(KernelId id) const;
  const Kernel& kernel(const KernelVariant& variant, std::uint32_t stride);
  std::uint32_t workgroupSize(const KernelVariant& variant) const;
  std::size_t chunkElements(const Dispatch& d, const KernelVariant& v, bool staged) const;
  void runChecked(const Dispatch& dispatch);
  void prepareSources(const Dispatch& d, const Plan& plan, std::array<Source, iface::kMaxBindings>& sources);
  void dispatchChunk(const Plan& plan, const Dispatch& d, std::uint64_t n,
                     std::span<const BufferRange> ranges, bool keep);
  void runDirect(const Dispatch& d, const Plan& plan, const std::array<Source, iface::kMaxBindings>& sources);
  void runStaged(const Dispatch& d, const Plan& plan, const std::array<Source, iface::kMaxBindings>& sources);

  Context context_;
  DeviceClass deviceClass_;
  bool staged_;
  std::uint64_t maxRange_;
  std::uint32_t maxGroups_;
  std::uint32_t workgroupSize_;  // 0: the variant's
  std::uint64_t maxAllocation_;
  bool hostImport_;
  PipelineCache cache_;
  std::map<std::pair<const KernelVariant*, std::uint32_t>, Kernel> kernels_;
  std::array<BufferSlot, iface::kMaxBindings> slots_;       // mapped host-visible arrays
  std::array<BufferSlot, iface::kMaxBindings> deviceRing_;  // staged path: device-local ring
  std::vector<Buffer> imports_;                             // this call's imported arrays
  Descriptors descriptors_;
  Commands commands_;
  CallInfo last_;
  bool lost_ = false;
};

}  // namespace vkrot::gpu
