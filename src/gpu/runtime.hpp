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
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "gpu/buffer.hpp"
#include "gpu/commands.hpp"
#include "gpu/context.hpp"
#include "gpu/descriptors.hpp"
#include "gpu/kernel.hpp"
#include "gpu/pipeline_cache.hpp"
#include "gpu/shared_device.hpp"

namespace vkrot::gpu {

struct RuntimeOptions {
  ContextOptions context;
  std::uint64_t maxStorageBufferRange = 0;  // 0: the device's limit
  std::uint32_t maxWorkGroupCount = 0;      // 0: the device's limit
  std::uint32_t workgroupSize = 0;          // 0: each variant's own (64 plain, 256 CPU-tuned)
  std::string pipelineCacheDir;             // the directory, resolved; empty or "-": no file
  bool forcePlainKernels = false;           // never the device-specific variants
  bool forceStaging = false;                // the discrete-GPU path, on any device
  bool hostImport = true;                   // import the caller's memory where possible
  bool shareDevice = true;                  // the process-wide SharedDevice (false: a private one)
  std::uint64_t maxStagingBytes = std::uint64_t(256) << 20;  // mapped + device-local staging
  std::chrono::milliseconds stagingIdle{2000};  // staging unused this long is freed
  std::chrono::microseconds maxBatchDelay{0};   // a submitter waits this long for batch-mates
  std::unique_ptr<Enumeration> enumeration;  // an instance already made (Backend::Auto)
};

// Counters of one Runtime (Engine::stats()).
struct RuntimeStats {
  std::uint64_t calls = 0, submits = 0, queueWaits = 0, bytesIn = 0, bytesOut = 0;
  std::uint64_t stagingBytes = 0, peakStagingBytes = 0;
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
  PushBlock push{};               // parameters (setParams); the header's end is set per chunk
  std::size_t count = 0;          // elements
  // Index iface::kBindingOut is the output; the rest are inputs, as the kernel's spec says.
  std::array<HostArray, iface::kMaxBindings> arrays{};
};

// What the last run() on the calling thread did (tests, bench/vk_probe).
struct CallInfo {
  const char* variant = "";          // the kernel variant of the main dispatches
  bool staged = false;               // device-local copies (discrete-GPU path)
  std::uint32_t importedArrays = 0;  // host arrays used in place (imported), not copied
  std::uint32_t chunks = 0;
  std::uint32_t dispatches = 0;
  std::uint32_t descriptorWrites = 0;  // descriptor sets written (0: all found again)
  std::uint32_t deviceBuffers = 0;     // arrays that were DeviceBuffers, bound in place
};

// Runs kernels on a SharedDevice for one Engine. Thread-safe: each call takes a lane (command
// buffer, fence, events, descriptor sets, staging buffers) from a pool of up to kMaxLanes, so
// any number of threads may call run() at once; their submissions are batched by the device.
//
// Small calls (fewer than smallCallElements()) are batched further: the calls that wait while
// one batch runs are packed into one command buffer, with one dispatch per kernel and layout
// that runs all of them (the <kernel>_multi variants read each call's header and parameters from
// a table), and one submit. Every small call takes that path, alone or not, so a call's bits
// never depend on what ran beside it.
class Runtime {
 public:
  // Most lanes (concurrent calls being recorded or in flight); more callers wait for one.
  static constexpr std::size_t kMaxLanes = 32;
  // Calls with fewer elements than this are batched as small calls: on GPUs, where reading a
  // call's record from the table costs little; on CPU devices (lavapipe) only the smallest,
  // since there every table read is a loop over the SIMD lanes: measured with vkrot_bench, the
  // multi-call kernel was 10-25% slower than a single call's for 128 to 2047 points, and as
  // fast for 64.
  static constexpr std::size_t kSmallCallGpu = 2048;
  static constexpr std::size_t kSmallCallCpuDevice = 128;
  // Most calls in one batch of small calls.
  static constexpr std::size_t kMaxBatchCalls = 256;

  explicit Runtime(RuntimeOptions options);
  ~Runtime();

  const DeviceInfo& info() const { return context().info(); }
  const Context& context() const { return device_->context(); }
  const SharedDevice& sharedDevice() const { return *device_; }
  const std::shared_ptr<SharedDevice>& sharedDevicePtr() const { return device_; }
  DeviceClass deviceClass() const { return deviceClass_; }
  const PipelineCache& pipelineCache() const { return device_->pipelineCache(); }

  // Runs the kernel over all elements: inputs to the device, kernel, output back. An output
  // whose `write` equals an input's `read` is computed in place. A call whose staging would
  // pass maxStagingBytes runs in pieces. Throws Error(Kind::Vulkan) on device failure; after
  // VK_ERROR_DEVICE_LOST every later call fails at once (and the shared device is dropped, so
  // that the next Engine makes a new one).
  void run(const Dispatch& dispatch);
  // What the calling thread's last run() on this runtime did.
  const CallInfo& lastCall() const;
  RuntimeStats stats() const;
  // Called after each batch of small calls ran, with its number of calls, on the thread that
  // ran it, before its callers return (quick; it must not call this runtime). Every small call
  // runs in exactly one batch. Set before the first call (not synchronised with calls).
  void setSmallBatchObserver(std::function<void(std::size_t calls)> observer) {
    onSmallBatch_ = std::move(observer);
  }

  // Calls with fewer elements than this are batched as small calls (kSmallCall*).
  std::size_t smallCallElements() const { return smallCall_; }

  // Elements per chunk for a dispatch (for tests).
  std::size_t chunkElements(const Dispatch& dispatch) const;

 private:
  struct Plan;
  struct Source;
  struct Lane;
  class LaneLease;
  struct SmallCall;
  struct BatchGroup;
  struct BatchLayout;

  const KernelVariant& variant(KernelId id) const;
  const Kernel& kernel(const KernelVariant& variant, std::uint32_t stride);
  std::uint32_t workgroupSize(const KernelVariant& variant) const;
  std::size_t chunkElements(const Dispatch& d, const KernelVariant& v, bool staged) const;
  void runPiece(const Dispatch& dispatch, Lane& lane);
  void runChecked(const Dispatch& dispatch, Lane& lane);
  void prepareSources(const Dispatch& d, const Plan& plan, Lane& lane,
                      std::array<Source, iface::kMaxBindings>& sources);
  void dispatchChunk(const Plan& plan, const Dispatch& d, std::uint64_t n,
                     std::span<const BufferRange> ranges, bool keep, Lane& lane);
  void runDirect(const Dispatch& d, const Plan& plan, const std::array<Source, iface::kMaxBindings>& sources, Lane& lane);
  void runStaged(const Dispatch& d, const Plan& plan, const std::array<Source, iface::kMaxBindings>& sources, Lane& lane);
  void submit(Lane& lane, std::uint64_t bytes);
  // Small calls (small_calls.cpp).
  bool isSmall(const Dispatch& d) const;
  std::uint64_t stagingPerByte() const;     // 2 on the staged path (host and device copies)
  std::uint64_t minBatchSlotBytes() const;  // the least a batch's buffer is made
  std::uint64_t batchBudget() const;        // staging for a batch's arrays
  void runSmall(const Dispatch& d);
  std::vector<SmallCall*> takeBatch();
  void runBatch(std::span<SmallCall* const> batch, Lane& lane);
  BatchLayout layoutBatch(std::span<SmallCall* const> batch);
  void reserveBatch(const BatchLayout& layout, Lane& lane);
  void packBatch(const BatchLayout& layout, Lane& lane);
  void recordBatch(std::span<const BatchGroup> groups, Lane& lane);
  std::unique_ptr<Lane> acquireLane();
  void releaseLane(std::unique_ptr<Lane> lane);
  void accountStaging(Lane& lane);

  std::shared_ptr<SharedDevice> device_;
  std::uint64_t subscription_ = 0;
  DeviceClass deviceClass_;
  bool staged_;
  std::size_t smallCall_;
  std::uint64_t maxRange_;
  std::uint32_t maxGroups_;
  std::uint32_t workgroupSize_;  // 0: the variant's
  std::uint64_t maxAllocation_;
  bool hostImport_;
  std::uint64_t maxStaging_;
  std::chrono::milliseconds stagingIdle_;
  std::chrono::microseconds batchDelay_;
  std::function<void(std::size_t)> onSmallBatch_;

  std::mutex lanesMutex_;
  std::condition_variable laneFreed_;
  std::vector<std::unique_ptr<Lane>> freeLanes_;  // most recently used last
  std::size_t lanes_ = 0;                         // made, free or in use

  std::mutex smallMutex_;                 // the queue of small calls and its leader
  std::condition_variable smallChanged_;  // (batch delay) a call arrived
  std::deque<SmallCall*> smallQueue_;     // not yet taken into a batch
  bool smallLeader_ = false;              // a caller leads: runs a batch or is about to

  mutable std::mutex callsMutex_;
  mutable std::map<std::thread::id, CallInfo> calls_;  // the last call of each thread

  SubmitCounters submitCounters_;
  std::atomic<std::uint64_t> callCount_{0}, bytesIn_{0}, bytesOut_{0};
  std::atomic<std::uint64_t> staging_{0}, peakStaging_{0};
};

}  // namespace vkrot::gpu
