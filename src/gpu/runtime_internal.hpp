// Runtime's plans and per-call resources, shared by src/gpu/runtime*.cpp (private to them).
#pragma once

#include <array>
#include <chrono>
#include <memory>
#include <vector>

#include "gpu/runtime.hpp"

namespace vkrot::gpu {

inline std::uint64_t ceilDiv(std::uint64_t a, std::uint64_t b) { return (a + b - 1) / b; }

// How one call is run.
struct Runtime::Plan {
  const KernelVariant* variant = nullptr;
  const Kernel* main = nullptr;
  const Kernel* tail = nullptr;  // the plain kernel, for the points a tuned one does not take
  std::uint32_t bindings = 0;
  std::uint64_t perInvocation = 1;
  std::uint64_t blockGranule = 1;  // the main kernel takes multiples of this many elements
  std::uint64_t count = 0, chunk = 0, chunks = 0;
  int alias = -1;  // the input binding the output shares (in place), or -1
  std::array<std::uint32_t, iface::kMaxBindings> elementBytes{};
};

// Where binding b's host array is on the device's side: an imported buffer that is the caller's
// memory (the array starts at `offset` in it), or persistent mapped segments.
struct Runtime::Source {
  const Buffer* imported = nullptr;
  vk::DeviceSize offset = 0;
  const BufferSlot* mapped = nullptr;
  std::uint64_t segmentElements = 0;
  std::uint32_t elementBytes = 0;

  BufferRange range(std::uint64_t first, std::uint64_t n) const {
    if (imported) return {imported->handle(), offset + first * elementBytes, n * elementBytes};
    const std::uint64_t s = first / segmentElements;
    return {mapped->segment(s).handle(), (first - s * segmentElements) * elementBytes,
            n * elementBytes};
  }
};

// The resources of one call in progress.
struct Runtime::Lane {
  explicit Lane(const Context& context) : descriptors(context), commands(context) {
    imports.reserve(iface::kMaxBindings);  // Source keeps pointers into it
  }
  std::array<BufferSlot, iface::kMaxBindings> slots;       // mapped host-visible arrays
  std::array<BufferSlot, iface::kMaxBindings> deviceRing;  // staged path: device-local ring
  std::array<BufferSlot, 2> tables;  // small-call batches: the call table and the group table
  std::vector<Buffer> imports;                             // this call's imported arrays
  Descriptors descriptors;
  Commands commands;
  CallInfo info;
  std::uint64_t heldBytes = 0;  // staging held, as last accounted
  std::chrono::steady_clock::time_point lastUsed = std::chrono::steady_clock::now();

  std::uint64_t stagingBytes() const {
    std::uint64_t n = 0;
    for (const auto& s : slots) n += s.bytes();
    for (const auto& s : deviceRing) n += s.bytes();
    for (const auto& s : tables) n += s.bytes();
    return n;
  }
  void releaseStaging() {
    for (auto& s : slots) s.release();
    for (auto& s : deviceRing) s.release();
    for (auto& s : tables) s.release();
    descriptors.forget();
  }
};

// A lane for the length of one call.
class Runtime::LaneLease {
 public:
  explicit LaneLease(Runtime& runtime) : runtime_(runtime), lane_(runtime.acquireLane()) {}
  ~LaneLease() { runtime_.releaseLane(std::move(lane_)); }
  Lane& operator*() { return *lane_; }

 private:
  Runtime& runtime_;
  std::unique_ptr<Lane> lane_;
};

}  // namespace vkrot::gpu
