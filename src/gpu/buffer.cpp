#include "gpu/buffer.hpp"

#include <algorithm>
#include <optional>
#include <span>

#include "gpu/vk_error.hpp"

namespace vkrot::gpu {
namespace {

struct MemoryChoice {
  std::uint32_t type;
  bool coherent;
};

// The first memory type in `allowed` that has all of `wanted` and none of `unwanted`, trying
// each preference in order.
std::optional<MemoryChoice> chooseMemory(const vk::PhysicalDeviceMemoryProperties& props,
                                         std::uint32_t allowed, MemoryKind kind) {
  using F = vk::MemoryPropertyFlagBits;
  struct Preference {
    vk::MemoryPropertyFlags wanted, unwanted;
  };
  static const Preference hostVisible[] = {
      {F::eHostVisible | F::eHostCoherent | F::eHostCached, {}},
      {F::eHostVisible | F::eHostCoherent, {}},
      {F::eHostVisible | F::eHostCached, {}},
      {F::eHostVisible, {}},
  };
  static const Preference deviceLocal[] = {
      {F::eDeviceLocal, F::eHostVisible},
      {F::eDeviceLocal, {}},
      {{}, {}},
  };
  const std::span<const Preference> preferences =
      kind == MemoryKind::DeviceLocal ? std::span<const Preference>(deviceLocal)
                                      : std::span<const Preference>(hostVisible);
  for (const auto& p : preferences) {
    for (std::uint32_t i = 0; i < props.memoryTypeCount; ++i) {
      const auto flags = props.memoryTypes[i].propertyFlags;
      if ((allowed & (1u << i)) && (flags & p.wanted) == p.wanted && !(flags & p.unwanted)) {
        return MemoryChoice{i, bool(flags & F::eHostCoherent)};
      }
    }
  }
  return std::nullopt;
}

vk::DeviceSize alignUp(vk::DeviceSize v, vk::DeviceSize a) { return (v + a - 1) / a * a; }

}  // namespace

Buffer::Buffer(const Context& context, vk::DeviceSize bytes, MemoryKind kind)
    : device_(&context.device()),
      size_(std::max<vk::DeviceSize>(bytes, 16)),
      atom_(context.limits().nonCoherentAtomSize) {
  buffer_ = vk::raii::Buffer(context.device(), vk::BufferCreateInfo({}, size_, kBufferUsage,
                                                                    vk::SharingMode::eExclusive));
  const auto requirements = buffer_.getMemoryRequirements();
  const auto choice =
      chooseMemory(context.physicalDevice().getMemoryProperties(), requirements.memoryTypeBits, kind);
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
  if (kind == MemoryKind::HostVisible) {
    mapped_ = static_cast<std::byte*>(memory_.mapMemory(0, VK_WHOLE_SIZE));
  }
}

Buffer::Buffer(const Context& context, vk::DeviceSize bytes, void* importFrom)
    : device_(&context.device()), size_(bytes), atom_(context.limits().nonCoherentAtomSize) {
  constexpr auto kHandle = vk::ExternalMemoryHandleTypeFlagBits::eHostAllocationEXT;
  const vk::ExternalMemoryBufferCreateInfo external(kHandle);
  buffer_ = vk::raii::Buffer(context.device(),
                             vk::BufferCreateInfo({}, size_, kBufferUsage,
                                                  vk::SharingMode::eExclusive, {}, &external));
  const auto requirements = buffer_.getMemoryRequirements();
  const auto host = context.device().getMemoryHostPointerPropertiesEXT(kHandle, importFrom);
  const std::uint32_t allowed = requirements.memoryTypeBits & host.memoryTypeBits;
  const auto choice = chooseMemory(context.physicalDevice().getMemoryProperties(), allowed,
                                   MemoryKind::HostVisible);
  if (!choice || !choice->coherent || requirements.size > bytes) {
    throw vk::SystemError(vk::make_error_code(vk::Result::eErrorInvalidExternalHandle),
                          "no coherent memory type for imported host memory");
  }
  allocationSize_ = bytes;
  const vk::ImportMemoryHostPointerInfoEXT import(kHandle, importFrom);
  memory_ = vk::raii::DeviceMemory(context.device(),
                                   vk::MemoryAllocateInfo(bytes, choice->type, &import));
  buffer_.bindMemory(*memory_, 0);
}

std::optional<Buffer> Buffer::importHost(const Context& context, void* host, vk::DeviceSize bytes) {
  checkFault(FaultPoint::AllocateMemory);  // an injected out-of-memory is reported, not avoided
  try {
    return Buffer(context, bytes, host);
  } catch (const vk::SystemError&) {
    return std::nullopt;  // e.g. memory the driver cannot pin: copy instead
  }
}

void Buffer::syncRange(vk::DeviceSize bytes, bool toDevice) const {
  if (coherent_ || bytes == 0 || !mapped_) return;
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

vk::DeviceSize BufferSlot::bytes() const {
  vk::DeviceSize n = 0;
  for (const auto& b : buffers_) n += b.size();
  return n;
}

bool BufferSlot::reserve(const Context& context, std::size_t segments, vk::DeviceSize bytes,
                         MemoryKind kind, vk::DeviceSize limit) {
  bool changed = false;
  for (std::size_t i = 0; i < segments; ++i) {
    if (i < buffers_.size() && buffers_[i].size() >= bytes) continue;
    // Grow by at least 1.5x so that slowly growing calls do not reallocate every time.
    vk::DeviceSize size = bytes;
    if (i < buffers_.size()) {
      size = std::max(size, std::min(limit, buffers_[i].size() + buffers_[i].size() / 2));
    }
    Buffer buffer(context, size, kind);
    if (i < buffers_.size()) {
      buffers_[i] = std::move(buffer);
    } else {
      buffers_.push_back(std::move(buffer));
    }
    changed = true;
  }
  return changed;
}

}  // namespace vkrot::gpu
