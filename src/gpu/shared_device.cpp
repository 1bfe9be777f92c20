#include "gpu/shared_device.hpp"

#include <cstdio>
#include <limits>

#include "gpu/vk_error.hpp"

namespace vkrot::gpu {
namespace {

using Key = std::tuple<std::string, bool, std::string>;  // selector, validation, cache directory

struct Registry {
  std::mutex mutex;
  std::map<Key, std::weak_ptr<SharedDevice>> devices;
  // Callers' devices, by handle, queue family and queue index.
  std::map<std::tuple<VkDevice, std::uint32_t, std::uint32_t>, std::weak_ptr<SharedDevice>> external;
};

Registry& registry() {
  static Registry r;
  return r;
}

}  // namespace

std::shared_ptr<SharedDevice> SharedDevice::acquire(const ContextOptions& options,
                                                    const std::string& cacheDir, bool share,
                                                    std::unique_ptr<Enumeration> enumeration) {
  if (!share) return std::make_shared<SharedDevice>(options, cacheDir, std::move(enumeration));
  auto& r = registry();
  // Made under the lock: two Engines created at once get one device.
  std::lock_guard lock(r.mutex);
  if (options.external) {
    // Every Engine on one queue of a device of the caller's shares its pipelines (the first
    // one's cache directory and queue mutex are used).
    const auto& e = *options.external;
    auto& slot = r.external[{e.device, e.queueFamily, e.queueIndex}];
    if (auto device = slot.lock(); device && !device->lost()) return device;
    auto device = std::make_shared<SharedDevice>(options, cacheDir, nullptr);
    slot = device;
    return device;
  }
  const Key key{options.device, options.validation, cacheDir};
  if (auto it = r.devices.find(key); it != r.devices.end()) {
    if (auto device = it->second.lock(); device && !device->lost()) return device;
  }
  auto device = std::make_shared<SharedDevice>(options, cacheDir, std::move(enumeration));
  r.devices[key] = device;
  return device;
}

std::optional<std::vector<DeviceInfo>> SharedDevice::knownDevices(const std::string& selector) {
  auto& r = registry();
  std::lock_guard lock(r.mutex);
  for (auto& [key, weak] : r.devices) {
    if (auto device = weak.lock(); device && !device->lost()) return device->context().devices(selector);
  }
  return std::nullopt;
}

namespace {
ContextOptions withCallback(ContextOptions options, std::function<void(const ValidationMessage&)> cb) {
  options.onValidationMessage = std::move(cb);
  return options;
}
std::unique_ptr<Enumeration> withCallback(std::unique_ptr<Enumeration> e,
                                          std::function<void(const ValidationMessage&)> cb) {
  if (e) e->setValidationCallback(std::move(cb));
  return e;
}
}  // namespace

SharedDevice::SharedDevice(const ContextOptions& options, const std::string& cacheDir,
                           std::unique_ptr<Enumeration> enumeration)
    : context_(withCallback(options, [this](const ValidationMessage& m) { deliver(m); }),
               options.external ? nullptr  // the caller's instance (gpu/external_context.hpp)
               : enumeration ? withCallback(std::move(enumeration), [this](const ValidationMessage& m) { deliver(m); })
                           : std::make_unique<Enumeration>(withCallback(options, [this](const ValidationMessage& m) { deliver(m); }))),
      cache_(context_, cacheDir) {}

SharedDevice::~SharedDevice() {
  // Pipelines go before the device (members after context_ are destroyed first anyway); the
  // cache writes its file in its destructor.
  kernels_.clear();
}

void SharedDevice::deliver(const ValidationMessage& message) {
  std::lock_guard lock(subscribersMutex_);
  if (subscribers_.empty()) {
    std::fprintf(stderr, "vkrot: validation %s: %s\n",
                 message.severity == ValidationMessage::Severity::Error ? "error" : "warning",
                 message.text.c_str());
    return;
  }
  for (auto& [id, callback] : subscribers_) callback(message);
}

std::uint64_t SharedDevice::subscribe(std::function<void(const ValidationMessage&)> callback) {
  if (!callback) {
    callback = [](const ValidationMessage& m) {
      std::fprintf(stderr, "vkrot: validation %s: %s\n",
                   m.severity == ValidationMessage::Severity::Error ? "error" : "warning",
                   m.text.c_str());
    };
  }
  std::lock_guard lock(subscribersMutex_);
  const std::uint64_t id = nextSubscriber_++;
  subscribers_.emplace(id, std::move(callback));
  return id;
}

void SharedDevice::unsubscribe(std::uint64_t id) {
  std::lock_guard lock(subscribersMutex_);
  subscribers_.erase(id);
}

const Kernel& SharedDevice::kernel(const KernelVariant& variant, std::uint32_t stride,
                                   std::uint32_t workgroupSize) {
  std::lock_guard lock(kernelsMutex_);
  const auto key = std::make_tuple(&variant, stride, workgroupSize);
  auto it = kernels_.find(key);
  if (it == kernels_.end()) {
    auto kernel = std::make_unique<Kernel>(context_, cache_.cache(), variant, stride, workgroupSize);
    it = kernels_.emplace(key, std::move(kernel)).first;
    cache_.markChanged();
  }
  return *it->second;
}

void SharedDevice::registerBuffer(const Buffer* buffer) {
  std::lock_guard lock(buffersMutex_);
  buffers_[buffer->mapped()] = buffer;
}

void SharedDevice::unregisterBuffer(const Buffer* buffer) {
  std::lock_guard lock(buffersMutex_);
  buffers_.erase(buffer->mapped());
}

const Buffer* SharedDevice::findBuffer(const void* p, std::uint64_t bytes) const {
  const auto* b = static_cast<const std::byte*>(p);
  std::lock_guard lock(buffersMutex_);
  auto it = buffers_.upper_bound(b);
  if (it == buffers_.begin()) return nullptr;
  --it;
  const Buffer* buffer = it->second;
  return b + bytes <= buffer->mapped() + buffer->size() ? buffer : nullptr;
}

void SharedDevice::markLost() {
  lost_ = true;
  auto& r = registry();
  std::lock_guard lock(r.mutex);
  for (auto it = r.devices.begin(); it != r.devices.end();) {
    auto device = it->second.lock();
    it = !device || device.get() == this ? r.devices.erase(it) : std::next(it);
  }
  for (auto it = r.external.begin(); it != r.external.end();) {
    auto device = it->second.lock();
    it = !device || device.get() == this ? r.external.erase(it) : std::next(it);
  }
}

vk::Result SharedDevice::submitAndWait(SubmitTicket& ticket, const vk::raii::Fence& fence,
                                       std::chrono::microseconds delay) {
  std::unique_lock lock(submitMutex_);
  pending_.push_back(&ticket);
  bool waited = false;
  for (;;) {
    if (ticket.done) {
      if (waited && ticket.counters) ++ticket.counters->queueWaits;
      return ticket.result;
    }
    const bool mine = !pending_.empty() &&
                      std::find(pending_.begin(), pending_.end(), &ticket) != pending_.end();
    if (!mine || inFlight_ >= kMaxInFlight) {
      waited = true;
      submitChanged_.wait(lock);
      continue;
    }
    // This thread submits: its own ticket and the others waiting now, oldest first.
    ++inFlight_;
    if (delay.count() > 0) {
      submitChanged_.wait_for(lock, delay);  // let more calls join
    }
    std::vector<SubmitTicket*> batch;
    std::vector<vk::CommandBuffer> buffers;
    std::uint64_t bytes = 0;
    bool includesMine = false;
    while (!pending_.empty()) {
      SubmitTicket* t = pending_.front();
      if (!batch.empty() && bytes + t->bytes > kBatchBytes && includesMine) break;
      pending_.pop_front();
      batch.push_back(t);
      buffers.push_back(t->commands);
      bytes += t->bytes;
      includesMine = includesMine || t == &ticket;
    }
    lock.unlock();
    vk::Result result = vk::Result::eSuccess;
    try {
      checkFault(FaultPoint::Submit);
      const auto& device = context_.device();
      device.resetFences(*fence);
      {
        // The caller's lock first (a device of the caller's that it submits to as well).
        std::unique_lock<std::mutex> callerQueue;
        if (std::mutex* m = context_.callerQueueMutex()) callerQueue = std::unique_lock(*m);
        std::lock_guard queue(queueMutex_);
        context_.queue().submit(vk::SubmitInfo({}, {}, buffers), *fence);
      }
      if (ticket.counters) ++ticket.counters->submits;
      result = device.waitForFences(*fence, VK_TRUE, std::numeric_limits<std::uint64_t>::max());
      checkFault(FaultPoint::Wait);  // after the real wait, so nothing is left in flight
    } catch (const vk::SystemError& e) {
      result = static_cast<vk::Result>(e.code().value());
    }
    if (result == vk::Result::eErrorDeviceLost) markLost();
    lock.lock();
    --inFlight_;
    for (SubmitTicket* t : batch) {
      t->result = result;
      t->done = true;
    }
    submitChanged_.notify_all();
  }
}

}  // namespace vkrot::gpu
