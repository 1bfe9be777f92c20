// The staged (discrete-GPU) path of Runtime: host-visible staging or imported arrays, copied
// through a ring of device-local buffers, the copies of one chunk overlapping the kernel of the
// next.
#include "gpu/runtime_internal.hpp"

namespace vkrot::gpu {
namespace {

// How many chunks' device buffers are in flight.
constexpr std::uint32_t kRing = 3;

using Stage = vk::PipelineStageFlagBits;
using Access = vk::AccessFlagBits;
constexpr vk::PipelineStageFlags kCopyOrKernel = Stage::eTransfer | Stage::eComputeShader;

}  // namespace

void Runtime::runStaged(const Dispatch& d, const Plan& plan,
                        const std::array<Source, iface::kMaxBindings>& sources, Lane& lane) {
  // A ring of device-local buffers, kRing chunks deep, per binding (in place: the output uses its
  // input's). Chunk c: copy in -> kernel -> copy out, ordered by events so that chunk c's kernel
  // runs while chunk c+1 is copied in and chunk c-1 copied out:
  //   copy-in(c) waits for copy-out(c - kRing) (its ring slot is free again);
  //   kernel(c) waits for copy-in(c) (event in[c]);
  //   copy-out(c) waits for kernel(c) (a barrier: later copies may wait for it too, they are
  //   recorded after kernel(c+1) was).
  const std::uint64_t ring = std::min<std::uint64_t>(kRing, plan.chunks);
  bool replaced = false;
  for (std::uint32_t b = 0; b < plan.bindings; ++b) {
    if (b == iface::kBindingOut && plan.alias >= 0) continue;
    // As large as one chunk of this call, not of the largest call (small calls stay small).
    replaced |= lane.deviceRing[b].reserve(context(), ring,
                                           std::min(plan.chunk, plan.count) * plan.elementBytes[b],
                                           MemoryKind::DeviceLocal, maxAllocation_);
  }
  if (replaced) lane.descriptors.forget();
  const std::uint32_t outRing =
      plan.alias >= 0 ? static_cast<std::uint32_t>(plan.alias) : iface::kBindingOut;
  auto deviceRange = [&](std::uint32_t b, std::uint64_t c, std::uint64_t n) {
    const std::uint32_t r = b == iface::kBindingOut ? outRing : b;
    return BufferRange{lane.deviceRing[r].segment(c % ring).handle(), 0, n * plan.elementBytes[b]};
  };
  auto chunkSize = [&](std::uint64_t c) { return std::min(plan.chunk, plan.count - c * plan.chunk); };
  auto inEvent = [](std::uint64_t c) { return 2 * c; };
  auto outEvent = [](std::uint64_t c) { return 2 * c + 1; };
  // Writes by copies and kernels before an event, made visible to what waits for it.
  const vk::MemoryBarrier toKernel(Access::eTransferWrite | Access::eShaderWrite,
                                   Access::eShaderRead | Access::eShaderWrite);
  const vk::MemoryBarrier toCopyIn(Access::eTransferWrite | Access::eShaderWrite, Access::eTransferWrite);
  const vk::MemoryBarrier toCopyOut(Access::eShaderWrite, Access::eTransferRead);

  auto process = [&](std::uint64_t c) {
    const std::uint64_t n = chunkSize(c);
    lane.commands.waitEvent(inEvent(c), kCopyOrKernel, Stage::eComputeShader, toKernel);
    std::array<BufferRange, iface::kMaxBindings> ranges;
    for (std::uint32_t b = 0; b < plan.bindings; ++b) ranges[b] = deviceRange(b, c, n);
    dispatchChunk(plan, d, n, std::span(ranges.data(), plan.bindings), true, lane);
    lane.commands.barrier(Stage::eComputeShader, Stage::eTransfer, toCopyOut);
    const BufferRange dst = sources[iface::kBindingOut].range(c * plan.chunk, n);
    lane.commands.copy(ranges[iface::kBindingOut].buffer, 0, dst.buffer, dst.offset, dst.size);
    lane.commands.setEvent(outEvent(c), kCopyOrKernel);
  };

  lane.commands.prepareEvents(2 * plan.chunks);
  for (std::uint64_t c = 0; c < plan.chunks; ++c) {
    const std::uint64_t n = chunkSize(c);
    if (c >= ring) lane.commands.waitEvent(outEvent(c - ring), kCopyOrKernel, Stage::eTransfer, toCopyIn);
    for (std::uint32_t b = 1; b < plan.bindings; ++b) {
      const BufferRange src = sources[b].range(c * plan.chunk, n);
      lane.commands.copy(src.buffer, src.offset, deviceRange(b, c, n).buffer, 0, src.size);
    }
    lane.commands.setEvent(inEvent(c), kCopyOrKernel);
    if (c >= 1) process(c - 1);
  }
  process(plan.chunks - 1);
  submit(lane, plan.count * plan.elementBytes[iface::kBindingOut]);
}

}  // namespace vkrot::gpu
