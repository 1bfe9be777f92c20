// Runtime's small calls: calls of fewer than smallCallElements() are queued; one caller at a time
// (the leader) takes every queued call (up to kMaxBatchCalls and the device's limits), packs
// their arrays one after another into the lane's mapped buffers, writes one record per call
// (header and parameters) and one call index per workgroup, and runs each group of calls with
// the same kernel and layout in one dispatch of the kernel's multi-call variant. One command
// buffer, one submit; then each call's results are copied out and its caller woken. Calls that
// arrive meanwhile form the next batch, so the busier the device, the larger the batches.
//
// Every small call takes this path, alone or not, and each element is computed on its own from
// its call's record, so a call's bits never depend on its batch-mates. Arguments were validated
// before a call got here; a device error fails every call of its batch (they shared the submit).
#include <algorithm>
#include <cstring>
#include <exception>
#include <string>

#include "gpu/runtime_internal.hpp"
#include "gpu/vk_error.hpp"

namespace vkrot::gpu {
namespace {

// Packed buffers and tables are made at least this large, so that batches of different sizes
// bind the same buffers and ranges and find their descriptor sets again.
constexpr std::uint64_t kMinSlotBytes = std::uint64_t(64) << 10;

std::uint64_t alignUp(std::uint64_t x, std::uint64_t a) { return ceilDiv(x, a) * a; }

// A call's record in the call table: CallHeader, then the kernel's parameters, in std430 array
// stride (whole 16-byte units).
std::uint64_t recordBytes(KernelId id) {
  return alignUp(sizeof(iface::CallHeader) + kernelSpec(id).paramsBytes, 16);
}

}  // namespace

struct Runtime::SmallCall {
  const Dispatch* d = nullptr;
  std::mutex mutex;              // guards done and lead
  std::condition_variable wake;  // done or lead
  bool done = false;             // its batch ran: error and info are set
  bool lead = false;             // its caller is to run the next batch
  std::exception_ptr error;
  CallInfo info;
};

// The calls of one batch with the same kernel, layout and element sizes: one dispatch.
struct Runtime::BatchGroup {
  const Kernel* kernel = nullptr;
  std::vector<SmallCall*> calls;
  std::vector<std::uint64_t> base;             // each call's first element
  std::vector<std::uint32_t> firstGroup;       // each call's first workgroup
  std::uint64_t elements = 0, workgroups = 0;  // in all
  std::array<std::uint64_t, iface::kMaxBindings> offset{};  // of its elements in slot b
  std::uint64_t recordOffset = 0, groupTableOffset = 0;     // in the two tables

  bool matches(const Dispatch& d) const {
    const Dispatch& first = *calls.front()->d;
    if (first.kernel != d.kernel || first.pointStride != d.pointStride) return false;
    for (std::uint32_t b = 0; b < iface::kMaxBindings; ++b) {
      if (first.arrays[b].elementBytes != d.arrays[b].elementBytes) return false;
    }
    return true;
  }
};

// A batch laid out: its groups, and the bytes used of each packed buffer and table.
struct Runtime::BatchLayout {
  std::vector<BatchGroup> groups;
  std::array<std::uint64_t, iface::kMaxBindings> slotBytes{};
  std::uint64_t recordBytes = 0, groupTableBytes = 0;
};

bool Runtime::isSmall(const Dispatch& d) const {
  if (d.count >= smallCall_) return false;
  const std::uint32_t bindings = kernelSpec(d.kernel).bindings;
  const std::uint64_t groups = ceilDiv(d.count, workgroupSize(multiCallVariant(d.kernel)));
  if (groups > maxGroups_) return false;
  std::uint64_t bytes = 0;
  for (std::uint32_t b = 0; b < bindings; ++b) {
    const HostArray& a = d.arrays[b];
    bytes += stagingPerByte() * d.count * a.elementBytes;
    // Beyond the device's range or the staging budget: the general path splits it.
    if (d.count * a.elementBytes > maxRange_ || bytes > batchBudget()) return false;
    // A DeviceBuffer is bound where it is, never copied.
    const void* p = b == iface::kBindingOut ? a.write : a.read;
    if (device_->findBuffer(p, d.count * a.elementBytes)) return false;
  }
  return true;
}

void Runtime::runSmall(const Dispatch& d) {
  SmallCall call;
  call.d = &d;
  bool lead = false;
  {
    std::lock_guard queue(smallMutex_);
    smallQueue_.push_back(&call);
    if (!smallLeader_) {
      smallLeader_ = lead = true;
    } else if (batchDelay_.count() > 0) {
      smallChanged_.notify_all();  // the leader may be waiting for batch-mates
    }
  }
  for (;;) {
    if (!lead) {
      // Each caller waits on its own mutex, so that waking the calls of a batch is one hand-off
      // each, not a stampede on the queue's lock.
      std::unique_lock own(call.mutex);
      call.wake.wait(own, [&] { return call.done || call.lead; });
      if (call.done) break;
      call.lead = false;
    }
    lead = false;
    std::vector<SmallCall*> batch;
    {
      std::unique_lock queue(smallMutex_);
      if (batchDelay_.count() > 0) {
        smallChanged_.wait_for(queue, batchDelay_, [&] { return smallQueue_.size() >= kMaxBatchCalls; });
      }
      batch = takeBatch();
    }
    try {
      LaneLease lease(*this);
      runBatch(batch, *lease);
      if (onSmallBatch_) onSmallBatch_(batch.size());
    } catch (const Error& e) {
      if (e.vkResult() == static_cast<std::int32_t>(vk::Result::eErrorDeviceLost)) device_->markLost();
      for (SmallCall* c : batch) c->error = std::current_exception();
    } catch (...) {
      for (SmallCall* c : batch) c->error = std::current_exception();
    }
    // The oldest waiting call leads the next batch (it takes everything that queued up
    // meanwhile); with none waiting, the next call to arrive leads. A call still queued cannot
    // return before it is done, so `next` stays valid until it is told.
    SmallCall* next = nullptr;
    {
      std::lock_guard queue(smallMutex_);
      if (smallQueue_.empty()) {
        smallLeader_ = false;
      } else {
        next = smallQueue_.front();
      }
    }
    if (next) {
      std::lock_guard other(next->mutex);
      next->lead = true;
      next->wake.notify_one();
    }
    // Each caller returns once it holds its mutex, which is after the notify below.
    for (SmallCall* c : batch) {
      if (c == &call) continue;
      std::lock_guard other(c->mutex);
      c->done = true;
      c->wake.notify_one();
    }
    if (std::find(batch.begin(), batch.end(), &call) != batch.end()) break;
  }
  {
    std::lock_guard calls(callsMutex_);
    calls_[std::this_thread::get_id()] = call.info;
  }
  if (call.error) std::rethrow_exception(call.error);
}

std::vector<Runtime::SmallCall*> Runtime::takeBatch() {
  // In arrival order, while the batch stays within the staging budget and every group within
  // maxStorageBufferRange and maxComputeWorkGroupCount (a call alone always fits: isSmall).
  std::vector<SmallCall*> batch;
  std::uint64_t bytes = 0;
  struct Load {
    KernelId kernel;
    std::uint32_t stride;
    std::uint64_t elements, groups;
  };
  std::vector<Load> loads;
  while (!smallQueue_.empty() && batch.size() < kMaxBatchCalls) {
    const Dispatch& d = *smallQueue_.front()->d;
    const std::uint32_t bindings = kernelSpec(d.kernel).bindings;
    std::uint64_t callBytes = 0, widest = 0;
    for (std::uint32_t b = 0; b < bindings; ++b) {
      callBytes += stagingPerByte() * d.count * d.arrays[b].elementBytes;
      widest = std::max<std::uint64_t>(widest, d.arrays[b].elementBytes);
    }
    auto load = std::find_if(loads.begin(), loads.end(),
                             [&](const Load& l) { return l.kernel == d.kernel && l.stride == d.pointStride; });
    const std::uint64_t groups = ceilDiv(d.count, workgroupSize(multiCallVariant(d.kernel)));
    if (!batch.empty()) {
      if (bytes + callBytes > batchBudget()) break;
      if (load != loads.end() &&
          ((load->elements + d.count) * widest > maxRange_ || load->groups + groups > maxGroups_)) {
        break;
      }
    }
    if (load == loads.end()) {
      loads.push_back({d.kernel, d.pointStride, 0, 0});
      load = loads.end() - 1;
    }
    load->elements += d.count;
    load->groups += groups;
    bytes += callBytes;
    batch.push_back(smallQueue_.front());
    smallQueue_.pop_front();
  }
  return batch;
}

Runtime::BatchLayout Runtime::layoutBatch(std::span<SmallCall* const> batch) {
  const std::uint64_t align = context().limits().minStorageBufferOffsetAlignment;
  BatchLayout layout;
  auto& groups = layout.groups;
  for (SmallCall* c : batch) {
    const Dispatch& d = *c->d;
    auto g = std::find_if(groups.begin(), groups.end(), [&](const BatchGroup& x) { return x.matches(d); });
    if (g == groups.end()) {
      groups.emplace_back();
      g = groups.end() - 1;
      g->kernel = &kernel(multiCallVariant(d.kernel), d.pointStride);
    }
    g->calls.push_back(c);
    g->base.push_back(g->elements);
    g->firstGroup.push_back(static_cast<std::uint32_t>(g->workgroups));
    g->elements += d.count;
    g->workgroups += ceilDiv(d.count, g->kernel->workgroupSize());
  }
  for (BatchGroup& g : groups) {
    const Dispatch& d = *g.calls.front()->d;
    for (std::uint32_t b = 0; b < g.kernel->bindings(); ++b) {
      g.offset[b] = alignUp(layout.slotBytes[b], align);
      layout.slotBytes[b] = g.offset[b] + g.elements * d.arrays[b].elementBytes;
    }
    g.recordOffset = alignUp(layout.recordBytes, align);
    layout.recordBytes = g.recordOffset + g.calls.size() * recordBytes(d.kernel);
    g.groupTableOffset = alignUp(layout.groupTableBytes, align);
    layout.groupTableBytes = g.groupTableOffset + g.workgroups * sizeof(std::uint32_t);
  }
  return layout;
}

std::uint64_t Runtime::stagingPerByte() const { return staged_ ? 2 : 1; }

std::uint64_t Runtime::minBatchSlotBytes() const {
  // At least kMinSlotBytes per buffer, but never so much that they crowd a small budget.
  return std::min(kMinSlotBytes, std::max<std::uint64_t>(maxStaging_ / 16, 256));
}

std::uint64_t Runtime::batchBudget() const {
  // The staging budget less the two tables (at their smallest; a batch of small calls needs
  // a few bytes of table per call).
  const std::uint64_t tables = 2 * minBatchSlotBytes();
  return maxStaging_ > 2 * tables ? maxStaging_ - tables : maxStaging_ / 2;
}

void Runtime::reserveBatch(const BatchLayout& layout, Lane& lane) {
  const std::uint64_t minBytes = minBatchSlotBytes();
  bool replaced = false;
  for (std::uint32_t b = 0; b < iface::kMaxBindings; ++b) {
    if (layout.slotBytes[b] == 0) continue;
    const std::uint64_t bytes = std::max(layout.slotBytes[b], minBytes);
    replaced |= lane.slots[b].reserve(context(), 1, bytes, MemoryKind::HostVisible, maxAllocation_);
    if (staged_) replaced |= lane.deviceRing[b].reserve(context(), 1, bytes, MemoryKind::DeviceLocal, maxAllocation_);
  }
  replaced |= lane.tables[0].reserve(context(), 1, std::max(layout.recordBytes, minBytes), MemoryKind::HostVisible,
                                     maxAllocation_);
  replaced |= lane.tables[1].reserve(context(), 1, std::max(layout.groupTableBytes, minBytes),
                                     MemoryKind::HostVisible, maxAllocation_);
  if (replaced) lane.descriptors.forget();
}

void Runtime::packBatch(const BatchLayout& layout, Lane& lane) {
  std::byte* records = lane.tables[0].segment(0).mapped();
  auto* groupCall = reinterpret_cast<std::uint32_t*>(lane.tables[1].segment(0).mapped());
  for (const BatchGroup& g : layout.groups) {
    const std::uint64_t stride = recordBytes(g.kernel->id());
    for (std::size_t i = 0; i < g.calls.size(); ++i) {
      const Dispatch& d = *g.calls[i]->d;
      for (std::uint32_t b = 1; b < g.kernel->bindings(); ++b) {
        const std::uint64_t eb = d.arrays[b].elementBytes;
        std::memcpy(lane.slots[b].segment(0).mapped() + g.offset[b] + g.base[i] * eb, d.arrays[b].read, d.count * eb);
      }
      PushBlock record = d.push;
      record.head.base = static_cast<std::uint32_t>(g.base[i]);
      record.head.end = static_cast<std::uint32_t>(g.base[i] + d.count);
      record.head.baseGroup = g.firstGroup[i];
      std::memcpy(records + g.recordOffset + i * stride, &record, stride);
      std::fill_n(groupCall + g.groupTableOffset / sizeof(std::uint32_t) + g.firstGroup[i],
                  ceilDiv(d.count, g.kernel->workgroupSize()), static_cast<std::uint32_t>(i));
    }
  }
  for (std::uint32_t b = 1; b < iface::kMaxBindings; ++b) {
    if (layout.slotBytes[b] > 0) lane.slots[b].segment(0).flush(layout.slotBytes[b]);
  }
  lane.tables[0].segment(0).flush(layout.recordBytes);
  lane.tables[1].segment(0).flush(layout.groupTableBytes);
}

void Runtime::runBatch(std::span<SmallCall* const> batch, Lane& lane) {
  // The batch's kernels, for messages: "rotate_quat", "rotate_quat, slerp_each".
  auto kernels = [&] {
    std::string names;
    for (SmallCall* c : batch) {
      const std::string name = kernelSpec(c->d->kernel).name;
      if ((", " + names + ", ").find(", " + name + ", ") == std::string::npos) {
        names += (names.empty() ? "" : ", ") + name;
      }
    }
    return names;
  };
  translateVulkanErrors(
      [&] {
        return "running kernel " + kernels() + " (a batch of " + std::to_string(batch.size()) +
               " small calls) on '" + context().info().name + "'";
      },
      [&] {
        try {
          const BatchLayout layout = layoutBatch(batch);
          lane.descriptors.beginCall();
          reserveBatch(layout, lane);
          packBatch(layout, lane);
          const auto writesBefore = lane.descriptors.writes();
          lane.commands.begin();
          recordBatch(layout.groups, lane);
          submit(lane, layout.slotBytes[iface::kBindingOut]);

          const Buffer& out = lane.slots[iface::kBindingOut].segment(0);
          out.invalidate(layout.slotBytes[iface::kBindingOut]);
          const auto writes = static_cast<std::uint32_t>(lane.descriptors.writes() - writesBefore);
          for (const BatchGroup& g : layout.groups) {
            for (std::size_t i = 0; i < g.calls.size(); ++i) {
              SmallCall& c = *g.calls[i];
              const HostArray& dst = c.d->arrays[iface::kBindingOut];
              std::memcpy(dst.write, out.mapped() + g.offset[iface::kBindingOut] + g.base[i] * dst.elementBytes,
                          c.d->count * dst.elementBytes);
              c.info = CallInfo{g.kernel->variant().name, staged_, 0, 1, static_cast<std::uint32_t>(layout.groups.size()),
                                writes, 0};
            }
          }
          device_->pipelineCache().save();
        } catch (...) {
          lane.descriptors.forget();
          throw;
        }
      });
}

void Runtime::recordBatch(std::span<const BatchGroup> groups, Lane& lane) {
  using Stage = vk::PipelineStageFlagBits;
  using Access = vk::AccessFlagBits;
  // Staged: the packed inputs to device-local copies first, and the outputs back after.
  auto bufferOf = [&](std::uint32_t b) -> const Buffer& {
    return staged_ ? lane.deviceRing[b].segment(0) : lane.slots[b].segment(0);
  };
  if (staged_) {
    for (const BatchGroup& g : groups) {
      const Dispatch& d = *g.calls.front()->d;
      for (std::uint32_t b = 1; b < g.kernel->bindings(); ++b) {
        lane.commands.copy(lane.slots[b].segment(0).handle(), g.offset[b], bufferOf(b).handle(), g.offset[b],
                           g.elements * d.arrays[b].elementBytes);
      }
    }
    lane.commands.barrier(Stage::eTransfer, Stage::eComputeShader,
                          vk::MemoryBarrier(Access::eTransferWrite, Access::eShaderRead));
  }
  for (const BatchGroup& g : groups) {
    // Each binding from the group's offset to the end of the buffer (within the device's range
    // limit): the same ranges for batches of any size, so the set is found again.
    std::array<BufferRange, kMaxDescriptorRanges> ranges;
    const std::uint32_t bindings = g.kernel->bindings();
    auto tail = [&](const Buffer& buffer, std::uint64_t offset) {
      return BufferRange{buffer.handle(), offset, std::min<std::uint64_t>(buffer.size() - offset, maxRange_)};
    };
    for (std::uint32_t b = 0; b < bindings; ++b) ranges[b] = tail(bufferOf(b), g.offset[b]);
    ranges[bindings] = tail(lane.tables[0].segment(0), g.recordOffset);
    ranges[bindings + 1] = tail(lane.tables[1].segment(0), g.groupTableOffset);
    const vk::DescriptorSet set = lane.descriptors.set(*g.kernel, std::span(ranges.data(), bindings + 2), true);
    lane.commands.dispatch(*g.kernel, set, PushBlock{}, static_cast<std::uint32_t>(g.workgroups));
  }
  if (staged_) {
    lane.commands.barrier(Stage::eComputeShader, Stage::eTransfer,
                          vk::MemoryBarrier(Access::eShaderWrite, Access::eTransferRead));
    for (const BatchGroup& g : groups) {
      const Dispatch& d = *g.calls.front()->d;
      lane.commands.copy(bufferOf(iface::kBindingOut).handle(), g.offset[iface::kBindingOut],
                         lane.slots[iface::kBindingOut].segment(0).handle(), g.offset[iface::kBindingOut],
                         g.elements * d.arrays[iface::kBindingOut].elementBytes);
    }
  }
}

}  // namespace vkrot::gpu
