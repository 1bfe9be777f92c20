#include "gpu/runtime.hpp"

#include <algorithm>
#include <cstring>
#include <numeric>

#include "gpu/runtime_internal.hpp"
#include "gpu/vk_error.hpp"

namespace vkrot::gpu {
namespace {

// Upper bound on one device buffer (a "segment"); calls larger than this use several.
constexpr std::uint64_t kMaxSegmentBytes = std::uint64_t(1) << 30;
// Arrays smaller than this are copied through the persistent mapped buffers even where they
// could be imported: an import costs a memory object, a buffer and one-call descriptor sets,
// which bench/vk_probe measured at tens of microseconds on lavapipe, the price of copying a few
// hundred KiB.
constexpr std::uint64_t kImportMinBytes = std::uint64_t(256) << 10;
// Staged path: bytes of the widest binding per chunk (so that the copies of one chunk overlap
// the kernel of another).
constexpr std::uint64_t kStagingChunkBytes = std::uint64_t(32) << 20;
// A call smaller than this that does not fill whole blocks of a tuned kernel runs the plain one
// alone: each dispatch costs lavapipe a hand-off to its compute threads (~20 us here, as much
// as the whole submit), more than the tuned kernel saves on a few thousand points
// (bench/vk_probe, "small calls").
constexpr std::uint64_t kPlainBelow = 2048;


}  // namespace

namespace {
ContextOptions withoutCallback(ContextOptions o) {
  o.onValidationMessage = nullptr;  // messages reach each Runtime's subscription
  return o;
}
}  // namespace

Runtime::Runtime(RuntimeOptions options)
    : device_(SharedDevice::acquire(withoutCallback(options.context), options.pipelineCacheDir,
                                    options.shareDevice, std::move(options.enumeration))),
      subscription_(options.context.validation ? device_->subscribe(options.context.onValidationMessage) : 0),
      deviceClass_(context().properties().deviceType == vk::PhysicalDeviceType::eCpu &&
                           context().shaderInt64() && !options.forcePlainKernels
                       ? DeviceClass::Cpu
                       : DeviceClass::Gpu),
      staged_(options.forceStaging ||
              context().properties().deviceType == vk::PhysicalDeviceType::eDiscreteGpu),
      smallCall_(deviceClass_ == DeviceClass::Cpu ? kSmallCallCpuDevice : kSmallCallGpu),
      maxRange_(context().limits().maxStorageBufferRange),
      maxGroups_(context().limits().maxComputeWorkGroupCount[0]),
      workgroupSize_(options.workgroupSize),
      maxAllocation_(0),
      hostImport_(options.hostImport && context().hostImportAlignment() > 0),
      maxStaging_(options.maxStagingBytes),
      stagingIdle_(options.stagingIdle),
      batchDelay_(options.maxBatchDelay) {
  if (options.maxStorageBufferRange) maxRange_ = std::min(maxRange_, options.maxStorageBufferRange);
  if (options.maxWorkGroupCount) maxGroups_ = std::min(maxGroups_, options.maxWorkGroupCount);
  const auto& limits = context().limits();
  const std::uint32_t deviceMax =
      std::min(limits.maxComputeWorkGroupSize[0], limits.maxComputeWorkGroupInvocations);
  if (workgroupSize_ > deviceMax) {
    if (subscription_) device_->unsubscribe(subscription_);
    throw Error(Error::Kind::InvalidArgument,
                "workgroup size " + std::to_string(workgroupSize_) +
                    " exceeds the device's limit of " + std::to_string(deviceMax));
  }
  auto chain = context().physicalDevice()
                   .getProperties2<vk::PhysicalDeviceProperties2,
                                   vk::PhysicalDeviceMaintenance3Properties>();
  maxAllocation_ = std::min<std::uint64_t>(
      kMaxSegmentBytes, chain.get<vk::PhysicalDeviceMaintenance3Properties>().maxMemoryAllocationSize);
}

Runtime::~Runtime() {
  freeLanes_.clear();
  if (subscription_) device_->unsubscribe(subscription_);
}

std::unique_ptr<Runtime::Lane> Runtime::acquireLane() {
  std::unique_lock lock(lanesMutex_);
  // Staging nobody used for a while, or past the budget, is given back.
  const auto now = std::chrono::steady_clock::now();
  const bool over = staging_.load() > maxStaging_;
  for (auto& lane : freeLanes_) {
    if (lane->heldBytes > 0 && (over || now - lane->lastUsed >= stagingIdle_)) {
      lane->releaseStaging();
      staging_ -= lane->heldBytes;
      lane->heldBytes = 0;
    }
  }
  if (freeLanes_.empty() && lanes_ >= kMaxLanes) {
    ++submitCounters_.queueWaits;
    laneFreed_.wait(lock, [&] { return !freeLanes_.empty(); });
  }
  if (!freeLanes_.empty()) {
    auto lane = std::move(freeLanes_.back());
    freeLanes_.pop_back();
    return lane;
  }
  ++lanes_;
  lock.unlock();
  try {
    return std::make_unique<Lane>(context());
  } catch (...) {
    std::lock_guard relock(lanesMutex_);
    --lanes_;
    laneFreed_.notify_one();
    throw;
  }
}

void Runtime::releaseLane(std::unique_ptr<Lane> lane) {
  accountStaging(*lane);
  lane->lastUsed = std::chrono::steady_clock::now();
  {
    std::lock_guard lock(lanesMutex_);
    freeLanes_.push_back(std::move(lane));
  }
  laneFreed_.notify_one();
}

void Runtime::accountStaging(Lane& lane) {
  const std::uint64_t now = lane.stagingBytes();
  if (now >= lane.heldBytes) {
    const std::uint64_t total = staging_ += now - lane.heldBytes;
    std::uint64_t peak = peakStaging_.load();
    while (total > peak && !peakStaging_.compare_exchange_weak(peak, total)) {
    }
  } else {
    staging_ -= lane.heldBytes - now;
  }
  lane.heldBytes = now;
}

const CallInfo& Runtime::lastCall() const {
  std::lock_guard lock(callsMutex_);
  return calls_[std::this_thread::get_id()];
}

RuntimeStats Runtime::stats() const {
  RuntimeStats s;
  s.calls = callCount_;
  s.submits = submitCounters_.submits;
  s.queueWaits = submitCounters_.queueWaits;
  s.bytesIn = bytesIn_;
  s.bytesOut = bytesOut_;
  s.stagingBytes = staging_;
  s.peakStagingBytes = peakStaging_;
  return s;
}

const KernelVariant& Runtime::variant(KernelId id) const { return kernelVariant(id, deviceClass_); }

std::uint32_t Runtime::workgroupSize(const KernelVariant& v) const {
  if (workgroupSize_) return workgroupSize_;
  const auto& limits = context().limits();
  return std::min({v.workgroupSize, limits.maxComputeWorkGroupSize[0],
                   limits.maxComputeWorkGroupInvocations});
}

const Kernel& Runtime::kernel(const KernelVariant& v, std::uint32_t stride) {
  return device_->kernel(v, stride, workgroupSize(v));
}

std::size_t Runtime::chunkElements(const Dispatch& d) const {
  return chunkElements(d, variant(d.kernel), staged_);
}

std::size_t Runtime::chunkElements(const Dispatch& d, const KernelVariant& v, bool staged) const {
  const auto& limits = context().limits();
  const auto bindings = kernelSpec(d.kernel).bindings;
  std::uint64_t align = limits.minStorageBufferOffsetAlignment;
  if (v.texelInputs) align = std::lcm(align, limits.minTexelBufferOffsetAlignment);
  const std::uint64_t perInvocation = v.elementsPerInvocation(d.pointStride);
  std::uint64_t limit = std::uint64_t(maxGroups_) * workgroupSize(v) * perInvocation;
  std::uint64_t granule = perInvocation;  // chunk starts: aligned offsets in every binding, and
  std::uint64_t widest = 1;               // whole blocks of the main kernel
  for (std::uint32_t b = 0; b < bindings; ++b) {
    const std::uint64_t bytes = d.arrays[b].elementBytes;
    limit = std::min(limit, maxRange_ / bytes);
    if (b >= iface::kBindingIn0 && b < iface::kBindingIn0 + v.texelInputs) {
      limit = std::min(limit, std::uint64_t(limits.maxTexelBufferElements) * 16 / bytes);
    }
    granule = std::lcm(granule, align / std::gcd(align, bytes));
    widest = std::max(widest, bytes);
  }
  if (staged) limit = std::min(limit, std::max<std::uint64_t>(kStagingChunkBytes / widest, granule));
  const std::uint64_t chunk = limit / granule * granule;
  if (chunk == 0) {
    throw Error(Error::Kind::InvalidArgument,
                "the device limits (maxStorageBufferRange " + std::to_string(maxRange_) +
                    " bytes, maxComputeWorkGroupCount " + std::to_string(maxGroups_) +
                    ") are too small for one aligned chunk of kernel " + v.name);
  }
  return static_cast<std::size_t>(chunk);
}

void Runtime::run(const Dispatch& d) {
  if (device_->lost()) {
    throw Error(Error::Kind::Vulkan,
                "the Vulkan device was lost in an earlier call; create a new Engine",
                static_cast<std::int32_t>(vk::Result::eErrorDeviceLost));
  }
  if (d.count == 0) return;
  ++callCount_;
  const std::uint32_t bindings = kernelSpec(d.kernel).bindings;
  std::uint64_t perElement = 0;
  for (std::uint32_t b = 0; b < bindings; ++b) {
    perElement += d.arrays[b].elementBytes;
    (b == iface::kBindingOut ? bytesOut_ : bytesIn_) += d.count * d.arrays[b].elementBytes;
  }
  if (isSmall(d)) {
    runSmall(d);
    return;
  }
  // Pieces within the staging budget (whole multiples of 64 elements: whole blocks of every
  // tuned kernel, 16-byte aligned in every layout; each element is computed on its own, so
  // where a call is split never changes a bit).
  std::uint64_t piece = d.count;
  if (staged_) perElement *= 2;  // host-visible staging and the device-local ring
  if (d.count * perElement > maxStaging_) {
    piece = std::max<std::uint64_t>(maxStaging_ / perElement / 64 * 64, 64);
  }
  LaneLease lease(*this);
  Lane& lane = *lease;
  CallInfo total{};
  for (std::uint64_t first = 0; first < d.count; first += piece) {
    Dispatch part = d;
    part.count = std::min<std::uint64_t>(piece, d.count - first);
    for (std::uint32_t b = 0; b < bindings; ++b) {
      const std::uint64_t offset = first * d.arrays[b].elementBytes;
      if (part.arrays[b].read) part.arrays[b].read = static_cast<const std::byte*>(d.arrays[b].read) + offset;
      if (part.arrays[b].write) part.arrays[b].write = static_cast<std::byte*>(d.arrays[b].write) + offset;
    }
    runPiece(part, lane);
    const CallInfo& p = lane.info;
    total = CallInfo{p.variant, p.staged, total.importedArrays + p.importedArrays, total.chunks + p.chunks,
                     total.dispatches + p.dispatches, total.descriptorWrites + p.descriptorWrites,
                     total.deviceBuffers + p.deviceBuffers};
  }
  std::lock_guard lock(callsMutex_);
  calls_[std::this_thread::get_id()] = total;
}

void Runtime::runPiece(const Dispatch& d, Lane& lane) {
  try {
    translateVulkanErrors(
        [&] {
          return std::string("running kernel ") + kernelSpec(d.kernel).name + " on '" +
                 context().info().name + "'";
        },
        [&] { runChecked(d, lane); });
  } catch (const Error& e) {
    lane.descriptors.forget();  // a failed call may have replaced buffers that kept sets refer to
    if (e.vkResult() == static_cast<std::int32_t>(vk::Result::eErrorDeviceLost)) device_->markLost();
    throw;
  }
}

void Runtime::submit(Lane& lane, std::uint64_t bytes) {
  SubmitTicket ticket;
  ticket.commands = lane.commands.finish();
  ticket.bytes = bytes;
  ticket.counters = &submitCounters_;
  const vk::Result result = device_->submitAndWait(ticket, lane.commands.fence(), batchDelay_);
  if (result != vk::Result::eSuccess) {
    throw vk::SystemError(vk::make_error_code(result), "vkQueueSubmit / vkWaitForFences");
  }
}

void Runtime::runChecked(const Dispatch& d, Lane& lane) {
  Plan plan;
  plan.variant = &variant(d.kernel);
  plan.main = &kernel(*plan.variant, d.pointStride);
  plan.perInvocation = plan.main->elementsPerInvocation();
  plan.bindings = plan.main->bindings();
  plan.count = d.count;
  plan.chunk = chunkElements(d, *plan.variant, staged_);
  plan.chunks = ceilDiv(plan.count, plan.chunk);
  for (std::uint32_t b = 0; b < plan.bindings; ++b) plan.elementBytes[b] = d.arrays[b].elementBytes;
  if (plan.perInvocation > 1) {
    // Blocks of the main kernel also keep the tail's offsets aligned.
    const std::uint64_t align = std::lcm<std::uint64_t>(context().limits().minStorageBufferOffsetAlignment,
                                                        context().limits().minTexelBufferOffsetAlignment);
    plan.blockGranule = plan.perInvocation;
    for (std::uint32_t b = 0; b < plan.bindings; ++b) {
      plan.blockGranule = std::lcm(plan.blockGranule, align / std::gcd<std::uint64_t>(align, plan.elementBytes[b]));
    }
    // Only the last chunk can end in a partial block (chunks are whole blocks).
    if (plan.count % plan.blockGranule != 0) {
      const KernelVariant& plain = kernelVariant(d.kernel, DeviceClass::Gpu);
      plan.tail = &kernel(plain, d.pointStride);
      if (plan.count < kPlainBelow) {
        plan.variant = &plain;
        plan.main = plan.tail;
        plan.tail = nullptr;
        plan.perInvocation = plan.blockGranule = 1;
        plan.chunk = chunkElements(d, plain, staged_);
        plan.chunks = ceilDiv(plan.count, plan.chunk);
      }
    }
  }
  // In place: the output shares the device buffer of the input it aliases.
  for (std::uint32_t b = 1; b < plan.bindings; ++b) {
    if (d.arrays[iface::kBindingOut].write == d.arrays[b].read) plan.alias = static_cast<int>(b);
  }

  lane.info = CallInfo{plan.variant->name, staged_, 0, static_cast<std::uint32_t>(plan.chunks), 0, 0};
  const auto writesBefore = lane.descriptors.writes();
  lane.descriptors.beginCall();
  lane.imports.clear();
  // The caller may free its arrays once the call returns: no import outlives the call.
  struct ReleaseImports {
    std::vector<Buffer>& imports;
    ~ReleaseImports() { imports.clear(); }
  } release{lane.imports};

  std::array<Source, iface::kMaxBindings> sources;
  prepareSources(d, plan, lane, sources);
  lane.commands.begin();
  if (staged_) {
    runStaged(d, plan, sources, lane);
  } else {
    runDirect(d, plan, sources, lane);
  }

  const Source& out = sources[iface::kBindingOut];
  if (!out.imported) {
    const auto bytes = plan.elementBytes[iface::kBindingOut];
    auto* dst = static_cast<std::byte*>(d.arrays[iface::kBindingOut].write);
    for (std::uint64_t first = 0, s = 0; first < plan.count; first += out.segmentElements, ++s) {
      const std::uint64_t n = std::min(out.segmentElements, plan.count - first);
      const Buffer& segment = out.mapped->segment(s);
      segment.invalidate(n * bytes);
      std::memcpy(dst + first * bytes, segment.mapped(), n * bytes);
    }
  }
  lane.info.descriptorWrites = static_cast<std::uint32_t>(lane.descriptors.writes() - writesBefore);
  device_->pipelineCache().save();
}

void Runtime::prepareSources(const Dispatch& d, const Plan& plan, Lane& lane,
                             std::array<Source, iface::kMaxBindings>& sources) {
  const auto& limits = context().limits();
  const vk::DeviceSize importAlign = context().hostImportAlignment();
  const std::uint64_t offsetAlign =
      std::lcm<std::uint64_t>(limits.minStorageBufferOffsetAlignment, limits.minTexelBufferOffsetAlignment);
  std::uint64_t widest = 0;
  for (std::uint32_t b = 0; b < plan.bindings; ++b) widest = std::max<std::uint64_t>(widest, plan.elementBytes[b]);
  const std::uint64_t segmentElements =
      std::max<std::uint64_t>(1, maxAllocation_ / (plan.chunk * widest)) * plan.chunk;
  const std::uint64_t segments = ceilDiv(plan.count, segmentElements);

  // Imports the pages holding the array (rounded out to whole pages: the kernels only touch the
  // array's own bytes, and the pages are the caller's, so the rounding reaches no memory that is
  // not mapped). Needs the array's start to be a valid descriptor offset in the imported buffer.
  auto tryImport = [&](const void* host, std::uint64_t bytes, Source& source) {
    // A DeviceBuffer's own memory: bound as it is, whatever its size.
    if (const Buffer* own = device_->findBuffer(host, bytes)) {
      const auto offset = static_cast<std::uint64_t>(static_cast<const std::byte*>(host) - own->mapped());
      if (offset % offsetAlign == 0) {
        source.imported = own;
        source.offset = offset;
        ++lane.info.deviceBuffers;
        return true;
      }
    }
    if (!hostImport_ || bytes < kImportMinBytes) return false;
    const auto address = reinterpret_cast<std::uintptr_t>(host);
    if (address % offsetAlign != 0) return false;
    const std::uintptr_t begin = address / importAlign * importAlign;
    const std::uintptr_t end = ceilDiv(address + bytes, importAlign) * importAlign;
    if (end - begin > maxAllocation_) return false;
    auto buffer = Buffer::importHost(context(), reinterpret_cast<void*>(begin), end - begin);
    if (!buffer) return false;
    lane.imports.push_back(std::move(*buffer));
    source.imported = &lane.imports.back();
    source.offset = address - begin;
    ++lane.info.importedArrays;
    return true;
  };

  bool replaced = false;
  auto map = [&](std::uint32_t b, Source& source) {
    replaced |= lane.slots[b].reserve(context(), segments,
                                      std::min(plan.count, segmentElements) * plan.elementBytes[b],
                                      MemoryKind::HostVisible, maxAllocation_);
    source.mapped = &lane.slots[b];
    source.segmentElements = segmentElements;
  };

  for (std::uint32_t b = 1; b < plan.bindings; ++b) {
    Source& source = sources[b];
    source.elementBytes = plan.elementBytes[b];
    const std::uint64_t bytes = plan.count * plan.elementBytes[b];
    if (tryImport(d.arrays[b].read, bytes, source)) continue;
    map(b, source);
    const auto* src = static_cast<const std::byte*>(d.arrays[b].read);
    for (std::uint64_t first = 0, s = 0; first < plan.count; first += segmentElements, ++s) {
      const std::uint64_t n = std::min(segmentElements, plan.count - first);
      std::memcpy(lane.slots[b].segment(s).mapped(), src + first * source.elementBytes, n * source.elementBytes);
      lane.slots[b].segment(s).flush(n * source.elementBytes);
    }
  }
  Source& out = sources[iface::kBindingOut];
  if (plan.alias >= 0) {
    out = sources[static_cast<std::size_t>(plan.alias)];
  } else {
    out.elementBytes = plan.elementBytes[iface::kBindingOut];
    if (!tryImport(d.arrays[iface::kBindingOut].write, plan.count * out.elementBytes, out)) {
      map(iface::kBindingOut, out);
    }
  }
  if (replaced) lane.descriptors.forget();
}

void Runtime::dispatchChunk(const Plan& plan, const Dispatch& d, std::uint64_t n,
                            std::span<const BufferRange> ranges, bool keep, Lane& lane) {
  const std::uint64_t body = plan.tail ? n / plan.blockGranule * plan.blockGranule : n;
  PushBlock push = d.push;
  // Each dispatch is bound to exactly the elements it touches, so that the two dispatches of a
  // chunk work on disjoint ranges (no barrier between them, and nothing for the validation layer
  // to flag).
  std::array<BufferRange, iface::kMaxBindings> part;
  auto slice = [&](std::uint64_t first, std::uint64_t count) {
    for (std::uint32_t b = 0; b < plan.bindings; ++b) {
      part[b] = {ranges[b].buffer, ranges[b].offset + first * plan.elementBytes[b],
                 count * plan.elementBytes[b]};
    }
    return std::span<const BufferRange>(part.data(), plan.bindings);
  };
  if (body > 0) {
    push.head.end = static_cast<std::uint32_t>(body);
    const std::uint64_t invocations = ceilDiv(body, plan.perInvocation);
    lane.commands.dispatch(*plan.main, lane.descriptors.set(*plan.main, slice(0, body), keep), push,
                           static_cast<std::uint32_t>(ceilDiv(invocations, plan.main->workgroupSize())));
    ++lane.info.dispatches;
  }
  if (body < n) {
    // The last few points, which do not fill a block of the tuned kernel: the plain kernel.
    const auto rest = slice(body, n - body);
    push.head.end = static_cast<std::uint32_t>(n - body);
    lane.commands.dispatch(*plan.tail, lane.descriptors.set(*plan.tail, rest, keep), push,
                           static_cast<std::uint32_t>(ceilDiv(n - body, plan.tail->workgroupSize())));
    ++lane.info.dispatches;
  }
}

void Runtime::runDirect(const Dispatch& d, const Plan& plan,
                        const std::array<Source, iface::kMaxBindings>& sources, Lane& lane) {
  bool keep = true;  // sets over imported (one-call) buffers are not kept
  for (std::uint32_t b = 0; b < plan.bindings; ++b) keep = keep && !sources[b].imported;
  std::array<BufferRange, iface::kMaxBindings> ranges;
  for (std::uint64_t c = 0; c < plan.chunks; ++c) {
    const std::uint64_t first = c * plan.chunk;
    const std::uint64_t n = std::min(plan.chunk, plan.count - first);
    for (std::uint32_t b = 0; b < plan.bindings; ++b) ranges[b] = sources[b].range(first, n);
    dispatchChunk(plan, d, n, std::span(ranges.data(), plan.bindings), keep, lane);
  }
  submit(lane, plan.count * plan.elementBytes[iface::kBindingOut]);
}

}  // namespace vkrot::gpu
