// One Vulkan device per process and configuration, shared by every Engine that asks for it:
// the instance, device, queue, pipeline cache and every pipeline, and the queue's submissions.
//
// Thread safety: every member function may be called from any thread. Pipelines are created
// under a mutex; submissions go through one combiner per queue (vkQueueSubmit is externally
// synchronised), which folds the calls that arrive while the device is busy into one
// vkQueueSubmit, with at most kMaxInFlight submissions in flight.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "gpu/buffer.hpp"
#include "gpu/context.hpp"
#include "gpu/kernel.hpp"
#include "gpu/pipeline_cache.hpp"

namespace vkrot::gpu {

// Counters of one Runtime's submissions (Engine::stats()).
struct SubmitCounters {
  std::atomic<std::uint64_t> submits{0};     // vkQueueSubmit calls this runtime's callers made
  std::atomic<std::uint64_t> queueWaits{0};  // calls that waited for another submission first
};

// One call's work, submitted with others.
struct SubmitTicket {
  vk::CommandBuffer commands;
  std::uint64_t bytes = 0;             // what the call moves (for the batch byte cap)
  SubmitCounters* counters = nullptr;  // counts the submit when this ticket's thread makes it
  // Filled in when the batch is done:
  bool done = false;
  vk::Result result = vk::Result::eSuccess;
};

class SharedDevice {
 public:
  // Most submissions in flight at once: while the device runs one batch, the next is recorded
  // and submitted (host copies of call k+1 overlap device work of call k).
  static constexpr std::uint32_t kMaxInFlight = 2;
  // Most bytes of calls in one submission.
  static constexpr std::uint64_t kBatchBytes = std::uint64_t(256) << 20;

  // The device for `options` and pipeline-cache directory `cacheDir`: the live one made with the
  // same selector, validation setting and cache directory (for a device of the caller's,
  // ContextOptions::external: the live one on the same VkDevice and queue), else a new one (on `enumeration`
  // when given, else on a new instance). `share` false: always a new, private one. A device
  // that was lost is never handed out again. Throws Error(Kind::NoDevice) as Context does.
  static std::shared_ptr<SharedDevice> acquire(const ContextOptions& options,
                                               const std::string& cacheDir, bool share,
                                               std::unique_ptr<Enumeration> enumeration = {});
  // The device list of a live shared device's instance (so that choosing a backend needs no
  // new instance), or nullopt when there is none.
  static std::optional<std::vector<DeviceInfo>> knownDevices(const std::string& selector);

  SharedDevice(const ContextOptions& options, const std::string& cacheDir,
               std::unique_ptr<Enumeration> enumeration);
  ~SharedDevice();
  SharedDevice(const SharedDevice&) = delete;
  SharedDevice& operator=(const SharedDevice&) = delete;

  const Context& context() const { return context_; }
  PipelineCache& pipelineCache() { return cache_; }
  const PipelineCache& pipelineCache() const { return cache_; }

  // The pipeline of `variant` for a point stride and workgroup size, created on first use.
  const Kernel& kernel(const KernelVariant& variant, std::uint32_t stride, std::uint32_t workgroupSize);

  // Validation messages go to every subscriber. Returns an id for unsubscribe().
  std::uint64_t subscribe(std::function<void(const ValidationMessage&)> callback);
  void unsubscribe(std::uint64_t id);

  // Submits the ticket's command buffer, with the other tickets waiting then, and waits until
  // the device finished it. `fence` (unsignalled, the caller's own) is used if this thread makes
  // the submission. `delay`: how long a submitter waits for more calls to join (0: none).
  // Returns the call's result (eSuccess, or the failing VkResult); a lost device is marked.
  vk::Result submitAndWait(SubmitTicket& ticket, const vk::raii::Fence& fence,
                           std::chrono::microseconds delay);

  // Buffers whose mapped memory the caller passes to the Engine as arrays (vkrot::DeviceBuffer):
  // a call finds them by address and binds them directly, with no copy.
  void registerBuffer(const Buffer* buffer);
  void unregisterBuffer(const Buffer* buffer);
  // The registered buffer whose mapped memory holds [p, p + bytes), or nullptr.
  const Buffer* findBuffer(const void* p, std::uint64_t bytes) const;

  // VK_ERROR_DEVICE_LOST was seen: no new Engine gets this device, every later call fails.
  bool lost() const { return lost_.load(); }
  void markLost();

 private:
  void deliver(const ValidationMessage& message);

  std::mutex subscribersMutex_;
  std::map<std::uint64_t, std::function<void(const ValidationMessage&)>> subscribers_;
  std::uint64_t nextSubscriber_ = 1;

  Context context_;
  PipelineCache cache_;

  std::mutex kernelsMutex_;
  std::map<std::tuple<const KernelVariant*, std::uint32_t, std::uint32_t>, std::unique_ptr<Kernel>> kernels_;

  std::mutex queueMutex_;  // vkQueueSubmit
  std::mutex submitMutex_;  // the combiner's state below
  std::condition_variable submitChanged_;
  std::deque<SubmitTicket*> pending_;
  std::uint32_t inFlight_ = 0;

  mutable std::mutex buffersMutex_;
  std::map<const std::byte*, const Buffer*> buffers_;  // by mapped address

  std::atomic<bool> lost_{false};
};

}  // namespace vkrot::gpu
