#include "gpu/runtime.hpp"

#include <algorithm>
#include <cstring>
#include <numeric>
#include <vector>

#include "gpu/vk_error.hpp"

namespace vkrot::gpu {
namespace {

// Upper bound on one device buffer (a "segment"); calls larger than this use several.
constexpr std::uint64_t kMaxSegmentBytes = std::uint64_t(1) << 30;

std::uint64_t maxAllocation(const Context& context) {
  auto chain = context.physicalDevice()
                   .getProperties2<vk::PhysicalDeviceProperties2,
                                   vk::PhysicalDeviceMaintenance3Properties>();
  return std::min<std::uint64_t>(
      kMaxSegmentBytes, chain.get<vk::PhysicalDeviceMaintenance3Properties>().maxMemoryAllocationSize);
}

std::uint64_t ceilDiv(std::uint64_t a, std::uint64_t b) { return (a + b - 1) / b; }

}  // namespace

Runtime::Runtime(const RuntimeOptions& options)
    : context_(options.context),
      maxRange_(context_.limits().maxStorageBufferRange),
      maxGroups_(context_.limits().maxComputeWorkGroupCount[0]),
      workgroupSize_(options.workgroupSize ? options.workgroupSize : iface::kDefaultWorkgroupSize),
      cache_(context_.device(), vk::PipelineCacheCreateInfo()),
      commands_(context_) {
  if (options.maxStorageBufferRange) maxRange_ = std::min(maxRange_, options.maxStorageBufferRange);
  if (options.maxWorkGroupCount) maxGroups_ = std::min(maxGroups_, options.maxWorkGroupCount);
  const auto& limits = context_.limits();
  if (workgroupSize_ > limits.maxComputeWorkGroupSize[0] ||
      workgroupSize_ > limits.maxComputeWorkGroupInvocations) {
    throw Error(Error::Kind::InvalidArgument,
                "workgroup size " + std::to_string(workgroupSize_) + " exceeds the device's limit of " +
                    std::to_string(std::min(limits.maxComputeWorkGroupSize[0],
                                            limits.maxComputeWorkGroupInvocations)));
  }
}

const Kernel& Runtime::kernel(KernelId id, std::uint32_t stride) {
  const auto key = std::make_pair(id, stride);
  auto it = kernels_.find(key);
  if (it == kernels_.end()) {
    it = kernels_.try_emplace(key, context_, cache_, id, stride, workgroupSize_).first;
  }
  return it->second;
}

std::size_t Runtime::chunkElements(const Dispatch& d) const {
  const auto bindings = kernelSpec(d.kernel).bindings;
  const std::uint64_t align = context_.limits().minStorageBufferOffsetAlignment;
  std::uint64_t limit = std::uint64_t(maxGroups_) * workgroupSize_;
  std::uint64_t granule = 1;  // chunk starts must be aligned offsets in every binding
  for (std::uint32_t b = 0; b < bindings; ++b) {
    const std::uint64_t bytes = d.arrays[b].elementBytes;
    limit = std::min(limit, maxRange_ / bytes);
    granule = std::lcm(granule, align / std::gcd(align, bytes));
  }
  const std::uint64_t chunk = limit / granule * granule;
  if (chunk == 0) {
    throw Error(Error::Kind::InvalidArgument,
                "the device limits (maxStorageBufferRange " + std::to_string(maxRange_) +
                    " bytes, maxComputeWorkGroupCount " + std::to_string(maxGroups_) +
                    ") are too small for one aligned chunk of kernel " + kernelSpec(d.kernel).name);
  }
  return static_cast<std::size_t>(chunk);
}

void Runtime::run(const Dispatch& d) {
  if (lost_) {
    throw Error(Error::Kind::Vulkan,
                "the Vulkan device was lost in an earlier call; create a new Engine",
                static_cast<std::int32_t>(vk::Result::eErrorDeviceLost));
  }
  if (d.count == 0) return;
  try {
    translateVulkanErrors(std::string("running kernel ") + kernelSpec(d.kernel).name + " on '" +
                              context_.info().name + "'",
                          [&] { runChecked(d); });
  } catch (const Error& e) {
    if (e.vkResult() == static_cast<std::int32_t>(vk::Result::eErrorDeviceLost)) lost_ = true;
    throw;
  }
}

void Runtime::runChecked(const Dispatch& d) {
  const Kernel& k = kernel(d.kernel, d.pointStride);
  const std::uint32_t bindings = k.bindings();
  const std::uint64_t count = d.count;
  const std::uint64_t chunk = chunkElements(d);
  const std::uint64_t chunks = ceilDiv(count, chunk);

  std::uint64_t widest = 0;
  for (std::uint32_t b = 0; b < bindings; ++b) widest = std::max<std::uint64_t>(widest, d.arrays[b].elementBytes);
  const std::uint64_t segmentElements =
      std::max<std::uint64_t>(1, maxAllocation(context_) / (chunk * widest)) * chunk;
  const std::uint64_t segments = ceilDiv(count, segmentElements);

  // In place: the output shares the device buffer of the input it aliases.
  int alias = -1;
  for (std::uint32_t b = 1; b < bindings; ++b) {
    if (d.arrays[iface::kBindingOut].write == d.arrays[b].read) alias = static_cast<int>(b);
  }
  const std::uint32_t outSlot = alias >= 0 ? static_cast<std::uint32_t>(alias) : iface::kBindingOut;

  for (std::uint32_t b = 0; b < bindings; ++b) {
    if (b == iface::kBindingOut && alias >= 0) continue;
    slots_[b].reserve(context_, segments, std::min(count, segmentElements) * d.arrays[b].elementBytes);
  }

  for (std::uint32_t b = 1; b < bindings; ++b) {
    const auto bytes = d.arrays[b].elementBytes;
    const auto* src = static_cast<const std::byte*>(d.arrays[b].read);
    for (std::uint64_t s = 0; s < segments; ++s) {
      const std::uint64_t first = s * segmentElements;
      const std::uint64_t n = std::min(segmentElements, count - first);
      std::memcpy(slots_[b].segment(s).mapped(), src + first * bytes, n * bytes);
      slots_[b].segment(s).flush(n * bytes);
    }
  }

  commands_.begin(static_cast<std::uint32_t>(chunks));
  std::array<vk::DescriptorBufferInfo, iface::kMaxBindings> ranges;
  iface::PushConstants push = d.push;
  for (std::uint64_t c = 0; c < chunks; ++c) {
    const std::uint64_t first = c * chunk;
    const std::uint64_t n = std::min(chunk, count - first);
    const std::uint64_t s = first / segmentElements;
    const std::uint64_t offset = first - s * segmentElements;
    for (std::uint32_t b = 0; b < bindings; ++b) {
      const std::uint32_t slot = b == iface::kBindingOut ? outSlot : b;
      const auto bytes = d.arrays[b].elementBytes;
      ranges[b] = vk::DescriptorBufferInfo(slots_[slot].segment(s).handle(), offset * bytes, n * bytes);
    }
    push.count = static_cast<std::uint32_t>(n);
    commands_.dispatch(k, std::span(ranges.data(), bindings), push,
                       static_cast<std::uint32_t>(ceilDiv(n, k.workgroupSize())));
  }
  commands_.submitAndWait();

  const auto bytes = d.arrays[iface::kBindingOut].elementBytes;
  auto* dst = static_cast<std::byte*>(d.arrays[iface::kBindingOut].write);
  for (std::uint64_t s = 0; s < segments; ++s) {
    const std::uint64_t first = s * segmentElements;
    const std::uint64_t n = std::min(segmentElements, count - first);
    slots_[outSlot].segment(s).invalidate(n * bytes);
    std::memcpy(dst + first * bytes, slots_[outSlot].segment(s).mapped(), n * bytes);
  }
}

}  // namespace vkrot::gpu
