// vkrot::Recorder: the engine's operations recorded into the caller's command buffers.
//
// Each record() builds its gpu::Dispatch with the very functions the host-array methods use
// (engine/ops.hpp), so arguments are validated and parameters prepared in one place.
// Those functions check arrays by their sizes and addresses; here the arrays are ranges of
// VkBuffers, so they get addresses in a synthetic space instead: the k-th distinct buffer of a
// call at (k + 1) * kRegion, plus the range's offset. Equal counts, "in place or disjoint" and
// "no partial overlap" then mean exactly that for buffer ranges. Nothing is ever read or written
// through these addresses; they are mapped back to (VkBuffer, offset) before recording.
#include "vkrot/record.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <numeric>
#include <string>
#include <vector>

#include "engine/reject.hpp"
#include "engine/engine_access.hpp"
#include "engine/ops.hpp"
#include "gpu/descriptors.hpp"
#include "gpu/kernel.hpp"
#include "gpu/runtime.hpp"
#include "gpu/shared_device.hpp"
#include "gpu/vk_error.hpp"

namespace vkrot {
namespace {

static_assert(sizeof(std::uintptr_t) == 8, "the synthetic address space needs 64-bit pointers");
constexpr std::uint64_t kRegion = std::uint64_t(1) << 40;  // bytes per buffer (1 TiB)

using engine::reject;

std::uint64_t ceilDiv(std::uint64_t a, std::uint64_t b) { return (a + b - 1) / b; }

// The buffers of one record() call, and their ranges as synthetic addresses.
class Ranges {
 public:
  Ranges(const gpu::Context& context, const char* call) : context_(context), call_(call) {}

  // The synthetic address of `count` elements of `bytes` bytes (alignment `align`) at `ref`,
  // after the per-buffer checks. `what` names the field ("in", "q", ...).
  template <class T>
  T* at(const BufferRef& ref, std::size_t count, std::uint32_t bytes, std::uint32_t align, const char* what) {
    const std::string field = std::string("record ") + call_ + ": " + what;
    if (!ref.buffer) reject(field + ".buffer is VK_NULL_HANDLE");
    const std::uint64_t deviceAlign = context_.limits().minStorageBufferOffsetAlignment;
    const std::uint64_t need = std::lcm<std::uint64_t>(deviceAlign, align);
    if (ref.offset % need != 0) {
      reject(field + ".offset " + std::to_string(ref.offset) + " is not a multiple of " + std::to_string(need) +
             " (the device's minStorageBufferOffsetAlignment is " + std::to_string(deviceAlign) + ", the element's alignment " +
             std::to_string(align) + " bytes)");
    }
    if (count > kRegion / bytes || ref.offset + count * bytes > kRegion) {
      reject(field + ": offset " + std::to_string(ref.offset) + " and " + std::to_string(count) +
             " elements reach past 1 TiB");
    }
    const std::uint64_t end = ref.offset + count * bytes;
    const auto& device = context_.device();
    const vk::DeviceSize size =
        vk::Device(*device).getBufferMemoryRequirements(vk::Buffer(ref.buffer), *device.getDispatcher()).size;
    if (end > size) {
      reject(field + ": offset " + std::to_string(ref.offset) + " + " + std::to_string(count) + " elements of " +
             std::to_string(bytes) + " bytes ends at byte " + std::to_string(end) + ", past the buffer's " +
             std::to_string(size) + " bytes (its memory requirements)");
    }
    std::size_t k = 0;
    while (k < n_ && buffers_[k] != ref.buffer) ++k;
    if (k == n_) buffers_[n_++] = ref.buffer;
    return reinterpret_cast<T*>(static_cast<std::uintptr_t>((k + 1) * kRegion + ref.offset));
  }

  ConstPointSpan inPoints(const BufferRef& ref, std::size_t count, PointLayout layout, const char* what) {
    if (layout == PointLayout::Xyz) return std::span<const glm::vec3>(at<const glm::vec3>(ref, count, 12, 4, what), count);
    return std::span<const glm::vec4>(at<const glm::vec4>(ref, count, 16, 16, what), count);
  }
  PointSpan outPoints(const BufferRef& ref, std::size_t count, PointLayout layout, const char* what) {
    if (layout == PointLayout::Xyz) return std::span<glm::vec3>(at<glm::vec3>(ref, count, 12, 4, what), count);
    return std::span<glm::vec4>(at<glm::vec4>(ref, count, 16, 16, what), count);
  }
  template <class T>
  std::span<T> array(const BufferRef& ref, std::size_t count, const char* what) {
    constexpr auto bytes = static_cast<std::uint32_t>(sizeof(T));
    return {at<T>(ref, count, bytes, bytes >= 16 ? 16 : 4, what), count};
  }

  // The buffer range behind a synthetic address.
  gpu::BufferRange resolve(const void* p, std::uint64_t bytes) const {
    const auto address = reinterpret_cast<std::uintptr_t>(p);
    return {vk::Buffer(buffers_.at(address / kRegion - 1)), address % kRegion, bytes};
  }

 private:
  const gpu::Context& context_;
  const char* call_;
  std::array<VkBuffer, iface::kMaxBindings> buffers_{};
  std::size_t n_ = 0;
};

}  // namespace

struct Recorder::Impl {
  gpu::Runtime& runtime;
  gpu::SharedDevice& device;
  gpu::Descriptors descriptors;
  std::size_t dispatches = 0;

  Impl(gpu::Runtime& r) : runtime(r), device(*r.sharedDevicePtr()), descriptors(r.context()) {}

  template <class Build>
  void record(VkCommandBuffer commands, const char* call, Build&& build) {
    if (!commands) reject(std::string("record ") + call + ": the command buffer is VK_NULL_HANDLE");
    Ranges ranges(device.context(), call);
    const gpu::Dispatch d = build(ranges);
    if (d.count == 0) return;
    gpu::translateVulkanErrors([&] { return std::string("recording kernel ") + gpu::kernelSpec(d.kernel).name; },
                               [&] { recordChecked(commands, d, ranges); });
  }

  void recordChecked(VkCommandBuffer commands, const gpu::Dispatch& d, const Ranges& ranges);
};

void Recorder::Impl::recordChecked(VkCommandBuffer commands, const gpu::Dispatch& d, const Ranges& ranges) {
  // The portable kernels: the device-tuned ones read their inputs as texel buffers, a usage the
  // caller's buffers need not have.
  const gpu::KernelVariant& variant = gpu::kernelVariant(d.kernel, gpu::DeviceClass::Gpu);
  const gpu::Kernel& kernel = device.kernel(variant, d.pointStride, variant.workgroupSize);
  device.pipelineCache().save();
  const std::uint32_t bindings = kernel.bindings();

  // Chunks as the host-array calls make them (maxStorageBufferRange, maxComputeWorkGroupCount,
  // offsets aligned in every binding), capped for this kernel's workgroup size.
  const auto& limits = device.context().limits();
  std::uint64_t granule = 1;
  std::array<gpu::BufferRange, iface::kMaxBindings> whole;
  for (std::uint32_t b = 0; b < bindings; ++b) {
    const std::uint64_t bytes = d.arrays[b].elementBytes;
    granule = std::lcm(granule, limits.minStorageBufferOffsetAlignment /
                                    std::gcd<std::uint64_t>(limits.minStorageBufferOffsetAlignment, bytes));
    const void* p = b == iface::kBindingOut ? d.arrays[b].write : d.arrays[b].read;
    whole[b] = ranges.resolve(p, d.count * bytes);
  }
  const std::uint64_t groupCap =
      std::uint64_t(limits.maxComputeWorkGroupCount[0]) * kernel.workgroupSize() / granule * granule;
  const std::uint64_t chunk = std::min<std::uint64_t>(runtime.chunkElements(d), groupCap);
  const std::uint64_t chunks = ceilDiv(d.count, chunk);

  // Every set first, so that a failure leaves the command buffer untouched.
  std::vector<vk::DescriptorSet> sets;
  sets.reserve(chunks);
  std::array<gpu::BufferRange, iface::kMaxBindings> part;
  for (std::uint64_t c = 0; c < chunks; ++c) {
    const std::uint64_t first = c * chunk, n = std::min(chunk, d.count - first);
    for (std::uint32_t b = 0; b < bindings; ++b) {
      const std::uint64_t bytes = d.arrays[b].elementBytes;
      part[b] = {whole[b].buffer, whole[b].offset + first * bytes, n * bytes};
    }
    sets.push_back(descriptors.set(kernel, std::span(part.data(), bindings), false));
  }

  // No barrier between chunks: they touch disjoint elements of every binding.
  const vk::CommandBuffer cmd(commands);
  const auto& dispatcher = *device.context().device().getDispatcher();
  cmd.bindPipeline(vk::PipelineBindPoint::eCompute, *kernel.pipeline(), dispatcher);
  for (std::uint64_t c = 0; c < chunks; ++c) {
    const std::uint64_t n = std::min(chunk, d.count - c * chunk);
    gpu::PushBlock push = d.push;
    push.head.end = static_cast<std::uint32_t>(n);
    cmd.bindDescriptorSets(vk::PipelineBindPoint::eCompute, *kernel.layout(), 0, sets[c], nullptr, dispatcher);
    if (kernel.pushBytes() > 0) {
      cmd.pushConstants(*kernel.layout(), vk::ShaderStageFlagBits::eCompute, 0, kernel.pushBytes(), &push, dispatcher);
    }
    cmd.dispatch(static_cast<std::uint32_t>(ceilDiv(n, kernel.workgroupSize())), 1, 1, dispatcher);
    ++dispatches;
  }
}

Recorder::Recorder(Engine& engine) {
  gpu::Runtime* runtime = EngineAccess::runtime(engine);
  if (!runtime || !runtime->context().borrowed()) {
    reject("Recorder needs a Vulkan engine built on an external device (Engine(ExternalDevice)); this engine is " +
           engine.describe() + (runtime ? ", on a device of vkrot's own" : ""));
  }
  impl_ = std::make_unique<Impl>(*runtime);
}

Recorder::~Recorder() = default;
Recorder::Recorder(Recorder&&) noexcept = default;
Recorder& Recorder::operator=(Recorder&&) noexcept = default;

void Recorder::reset() {
  impl_->descriptors.beginCall();
  impl_->dispatches = 0;
}

std::size_t Recorder::dispatches() const { return impl_->dispatches; }

using engine::composeEachOp, engine::composeRightOp, engine::deskewOp, engine::rodriguesEachOp,
    engine::rodriguesOp, engine::rotateEachOp, engine::rotateOp, engine::slerpArcOp,
    engine::slerpEachOp, engine::transformOp;

// Each builds its arrays in the order of the op's fields (so the first bad field is reported).
void Recorder::record(VkCommandBuffer commands, const op::Rotate& o) {
  impl_->record(commands, "rotate", [&](Ranges& r) {
    const auto in = r.inPoints(o.in, o.count, o.layout, "in");
    return rotateOp(o.q, in, r.outPoints(o.out, o.count, o.layout, "out"));
  });
}

void Recorder::record(VkCommandBuffer commands, const op::RotateEach& o) {
  impl_->record(commands, "rotate", [&](Ranges& r) {
    const auto q = r.array<const glm::quat>(o.q, o.count, "q");
    const auto in = r.inPoints(o.in, o.count, o.layout, "in");
    return rotateEachOp(q, in, r.outPoints(o.out, o.count, o.layout, "out"));
  });
}

void Recorder::record(VkCommandBuffer commands, const op::RotateAxisAngle& o) {
  impl_->record(commands, "rotateAxisAngle", [&](Ranges& r) {
    const auto in = r.inPoints(o.in, o.count, o.layout, "in");
    return rodriguesOp(o.axis, o.angle, in, r.outPoints(o.out, o.count, o.layout, "out"));
  });
}

void Recorder::record(VkCommandBuffer commands, const op::RotateAxisAngleEach& o) {
  impl_->record(commands, "rotateAxisAngle", [&](Ranges& r) {
    const auto axisAngle = r.array<const glm::vec4>(o.axisAngle, o.count, "axisAngle");
    const auto in = r.inPoints(o.in, o.count, o.layout, "in");
    return rodriguesEachOp(axisAngle, in, r.outPoints(o.out, o.count, o.layout, "out"));
  });
}

void Recorder::record(VkCommandBuffer commands, const op::Transform& o) {
  impl_->record(commands, "transform", [&](Ranges& r) {
    const auto in = r.inPoints(o.in, o.count, o.layout, "in");
    return transformOp(o.pose, in, r.outPoints(o.out, o.count, o.layout, "out"));
  });
}

void Recorder::record(VkCommandBuffer commands, const op::TransformInterpolated& o) {
  impl_->record(commands, "transformInterpolated", [&](Ranges& r) {
    const auto tau = r.array<const float>(o.tau, o.count, "tau");
    const auto in = r.inPoints(o.in, o.count, o.layout, "in");
    return deskewOp(o.start, o.end, tau, in, r.outPoints(o.out, o.count, o.layout, "out"),
                                           o.rotateOnly);
  });
}

void Recorder::record(VkCommandBuffer commands, const op::Slerp& o) {
  impl_->record(commands, "slerp", [&](Ranges& r) {
    const auto q0 = r.array<const glm::quat>(o.q0, o.count, "q0");
    const auto q1 = r.array<const glm::quat>(o.q1, o.count, "q1");
    const auto t = r.array<const float>(o.t, o.count, "t");
    return slerpEachOp(q0, q1, t, r.array<glm::quat>(o.out, o.count, "out"), o.path);
  });
}

void Recorder::record(VkCommandBuffer commands, const op::SlerpArc& o) {
  impl_->record(commands, "slerp", [&](Ranges& r) {
    const auto t = r.array<const float>(o.t, o.count, "t");
    return slerpArcOp(o.q0, o.q1, t, r.array<glm::quat>(o.out, o.count, "out"), o.path);
  });
}

void Recorder::record(VkCommandBuffer commands, const op::Compose& o) {
  impl_->record(commands, "compose", [&](Ranges& r) {
    const auto a = r.array<const glm::quat>(o.a, o.count, "a");
    const auto b = r.array<const glm::quat>(o.b, o.count, "b");
    return composeEachOp(a, b, r.array<glm::quat>(o.out, o.count, "out"));
  });
}

void Recorder::record(VkCommandBuffer commands, const op::ComposeRight& o) {
  impl_->record(commands, "compose", [&](Ranges& r) {
    const auto a = r.array<const glm::quat>(o.a, o.count, "a");
    return composeRightOp(a, o.b, r.array<glm::quat>(o.out, o.count, "out"));
  });
}

}  // namespace vkrot
