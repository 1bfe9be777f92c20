#include "gpu/buffer.hpp"

#include <algorithm>
#include <optional>

#include "gpu/vk_error.hpp"

namespace vkrot::gpu {
namespace {

struct MemoryChoice {
  std::uint32_t type;
  bool coherent;
};

std::optional<MemoryChoice> chooseMemory(const vk::PhysicalDeviceMemoryProperties& props,
                                         std::uint32_t allowed) {
  using F = vk::MemoryPropertyFlagBits;
  const vk::MemoryPropertyFlags preferences[] = {
      F::eHostVisible | F::eHostCoherent | F::eHostCached,
      F::eHostVisible | F::eHostCoherent,
      F::eHostVisible | F::eHostCached,
      F::eHostVisible,
  };
  for (const auto wanted : preferences) {
    for (std::uint32_t i = 0; i < props.memoryTypeCount; ++i) {
      if ((allowed & (1u << i)) && (props.memoryTypes[i].propertyFlags & wanted) == wanted) {
        return MemoryChoice{i, bool(props.memoryTypes[i].propertyFlags & F::eHostCoherent)};
      }
    }
  }
  return std::nullopt;
}

vk::DeviceSize alignUp(vk::DeviceSize v, vk::DeviceSize a) { return (v + a - 1) / a * a; }

}  // namespace

Buffer::Buffer(const Context& context, vk::DeviceSize bytes)
    : device_(&context.device()),
      size_(std::max<vk::DeviceSize>(bytes, 16)),
      atom_(context.limits().nonCoherentAtomSize) {
  buffer_ = vk::raii::Buffer(context.device(),
                             vk::BufferCreateInfo({}, size_, vk::BufferUsageFlagBits::eStorageBuffer,
                                                  vk::SharingMode::eExclusive));
  const auto requirements = buffer_.getMemoryRequirements();
  const auto choice =
      chooseMemory(context.physicalDevice().getMemoryProperties(), requirements.memoryTypeBits);
  if (!choice) {
    throw Error(Error::Kind::Vulkan, "device '" + context.info().name +
                                         "' offers no host-visible memory for storage buffers");
  }
  coherent_ = choice->coherent;
  allocationSize_ = requirements.size;
  checkFault(FaultPoint::AllocateMemory);
  memory_ = vk::raii::DeviceMemory(context.device(),
                                   vk::MemoryAllocateInfo(requirements.size, choice->type));
  buffer_.bindMemory(*memory_, 0);
  mapped_ = static_cast<std::byte*>(memory_.mapMemory(0, VK_WHOLE_SIZE));
}

void Buffer::syncRange(vk::DeviceSize bytes, bool toDevice) const {
  if (coherent_ || bytes == 0) return;
  // Non-coherent ranges must be whole atoms or reach the end of the allocation.
  const vk::DeviceSize aligned = alignUp(bytes, atom_);
  const vk::MappedMemoryRange range(*memory_, 0, aligned >= allocationSize_ ? VK_WHOLE_SIZE : aligned);
  if (toDevice) {
    device_->flushMappedMemoryRanges(range);
  } else {
    device_->invalidateMappedMemoryRanges(range);
  }
}

void Buffer::flush(vk::DeviceSize bytes) const { syncRange(bytes, true); }
void Buffer::invalidate(vk::DeviceSize bytes) const { syncRange(bytes, false); }

void BufferSlot::reserve(const Context& context, std::size_t segments, vk::DeviceSize bytes) {
  for (std::size_t i = 0; i < segments; ++i) {
    if (i < buffers_.size() && buffers_[i].size() >= bytes) continue;
    // Grow by at least 1.5x so that slowly growing calls do not reallocate every time.
    vk::DeviceSize size = bytes;
    if (i < buffers_.size()) size = std::max(size, buffers_[i].size() + buffers_[i].size() / 2);
    Buffer buffer(context, size);
    if (i < buffers_.size()) {
      buffers_[i] = std::move(buffer);
    } else {
      buffers_.push_back(std::move(buffer));
    }
  }
}

}  // namespace vkrot::gpu
