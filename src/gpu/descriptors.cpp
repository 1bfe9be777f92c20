#include "gpu/descriptors.hpp"

#include <algorithm>
#include <bit>

namespace vkrot::gpu {
namespace {

// Kept sets before the cache starts over (a long-running program that keeps changing sizes
// would otherwise grow it without bound).
constexpr std::uint32_t kKeptSets = 64;
// Sets one call may add to the cache; a call split into more chunks uses one-call sets for the
// rest (each chunk has its own ranges, so a long call would only flush the cache).
constexpr std::uint32_t kMaxKeptPerCall = 8;
constexpr std::uint32_t kTexelBindings = 3;
constexpr std::uint32_t kStorageBindings = kMaxDescriptorRanges;  // multi-call: + 2 tables

// Storage ranges a kernel's set takes: its bindings, then (multi-call) the two tables.
std::uint32_t rangesOf(const Kernel& kernel) { return kernel.bindings() + (kernel.multiCall() ? 2u : 0u); }
// The binding number of range r.
std::uint32_t bindingOf(const Kernel& kernel, std::uint32_t r) {
  if (r < kernel.bindings()) return r;
  return r == kernel.bindings() ? iface::kBindingCalls : iface::kBindingGroupCalls;
}

vk::raii::DescriptorPool makePool(const Context& context, std::uint32_t sets) {
  const std::array<vk::DescriptorPoolSize, 2> sizes{
      vk::DescriptorPoolSize(vk::DescriptorType::eStorageBuffer, sets * kStorageBindings),
      vk::DescriptorPoolSize(vk::DescriptorType::eUniformTexelBuffer, sets * kTexelBindings)};
  return vk::raii::DescriptorPool(context.device(), vk::DescriptorPoolCreateInfo({}, sets, sizes));
}

std::uint64_t handleBits(vk::Buffer buffer) {
  return std::bit_cast<std::uint64_t>(static_cast<VkBuffer>(buffer));
}

}  // namespace

Descriptors::Descriptors(const Context& context)
    : context_(&context), keptPool_(makePool(context, kKeptSets)) {}

void Descriptors::beginCall() {
  callViews_.clear();
  retired_.clear();
  if (callUsed_ > 0) callPool_.reset();
  callUsed_ = 0;
  // Start over between calls, never during one (its commands may refer to kept sets).
  if (kept_.size() + kMaxKeptPerCall > kKeptSets) forget();
  keptThisCall_ = 0;
}

void Descriptors::forget() {
  if (kept_.empty()) return;
  kept_.clear();
  keptPool_.reset();
}

void Descriptors::growCallPool() {
  // The full pool's sets may already be recorded in this call's commands: park it until the call
  // ends. One call rarely needs more than a few sets, so this happens once or twice in a
  // program's life.
  if (callCapacity_ > 0) retired_.push_back(std::move(callPool_));
  callCapacity_ = std::max(callCapacity_ * 2, 8u);
  callPool_ = makePool(*context_, callCapacity_);
  callUsed_ = 0;
}

vk::DescriptorSet Descriptors::write(const Kernel& kernel, std::span<const BufferRange> ranges,
                                     const vk::raii::DescriptorPool& pool,
                                     std::vector<vk::raii::BufferView>& views) {
  const vk::DescriptorSetLayout layout = *kernel.setLayout();
  const auto& device = context_->device();
  // Sets are freed with their pool (reset), not individually.
  const vk::DescriptorSet set =
      (*device).allocateDescriptorSets(vk::DescriptorSetAllocateInfo(*pool, layout),
                                       *device.getDispatcher()).front();
  std::array<vk::WriteDescriptorSet, kStorageBindings + kTexelBindings> writes;
  std::array<vk::DescriptorBufferInfo, kStorageBindings> infos;
  std::array<vk::BufferView, kTexelBindings> texels;
  std::uint32_t n = 0;
  for (std::uint32_t b = 0; b < rangesOf(kernel); ++b) {
    infos[b] = vk::DescriptorBufferInfo(ranges[b].buffer, ranges[b].offset, ranges[b].size);
    writes[n++] = vk::WriteDescriptorSet(set, bindingOf(kernel, b), 0, 1, vk::DescriptorType::eStorageBuffer,
                                         nullptr, &infos[b]);
  }
  for (std::uint32_t t = 0; t < kernel.texelInputs(); ++t) {
    // RGBA32F texels over the input's range, rounded down to whole texels (the kernels read only
    // whole blocks). A range under one texel (a single packed point, which the plain kernel
    // handles) still needs a valid view: the buffer's first texel, never read.
    const BufferRange& r = ranges[iface::kBindingIn0 + t];
    vk::DeviceSize offset = r.offset, size = r.size / 16 * 16;
    if (size == 0) offset = 0, size = 16;
    views.emplace_back(device, vk::BufferViewCreateInfo({}, r.buffer,
                                                        vk::Format::eR32G32B32A32Sfloat, offset, size));
    texels[t] = *views.back();
    writes[n++] = vk::WriteDescriptorSet(set, iface::kBindingTexelIn0 + t, 0, 1,
                                         vk::DescriptorType::eUniformTexelBuffer, nullptr, nullptr,
                                         &texels[t]);
  }
  device.updateDescriptorSets(vk::ArrayProxy<const vk::WriteDescriptorSet>(n, writes.data()), nullptr);
  ++writes_;
  return set;
}

vk::DescriptorSet Descriptors::set(const Kernel& kernel, std::span<const BufferRange> ranges,
                                   bool keep) {
  Key key{&kernel, {}};
  for (std::uint32_t b = 0; b < rangesOf(kernel); ++b) {
    key.ranges[3 * b] = handleBits(ranges[b].buffer);
    key.ranges[3 * b + 1] = ranges[b].offset;
    key.ranges[3 * b + 2] = ranges[b].size;
  }
  if (keep) {
    if (auto it = kept_.find(key); it != kept_.end()) return it->second.set;
  }
  if (!keep || keptThisCall_ >= kMaxKeptPerCall || kept_.size() >= kKeptSets) {
    if (callUsed_ >= callCapacity_) growCallPool();
    ++callUsed_;
    return write(kernel, ranges, callPool_, callViews_);
  }
  ++keptThisCall_;
  Kept kept;
  kept.set = write(kernel, ranges, keptPool_, kept.views);
  return kept_.emplace(key, std::move(kept)).first->second.set;
}

}  // namespace vkrot::gpu
