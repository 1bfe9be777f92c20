// The hard cap on memory held by messages not yet admitted (--max-pending-bytes). gRPC reads and
// assembles a unary message whole before a registered method sees it, so the service could not
// bound how many arrive at once. With the cap, the unary methods that carry points are served
// through gRPC's generic API (rotation_service.cpp) and a call's message is only read once the
// gate gives it room: before that a call holds at most its HTTP/2 flow-control window (the
// server announces a fixed one: no BDP probing), charged `waitCharge`; while its message is read
// and parsed, the most one can take (raw and parsed, gRPC's receive limit each), `readCharge`.
// A call for which even `waitCharge` would pass the cap is refused at once. Thread-safe.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <unordered_map>

namespace vkrot::service {

class PendingGate {
 public:
  PendingGate(std::uint64_t capBytes, std::uint64_t waitCharge, std::uint64_t readCharge)
      : cap_(capBytes), waitCharge_(waitCharge), readCharge_(readCharge) {}

  // How a call entered: refused (the cap would be passed), free to read now, or queued (its
  // `onReadable` runs later, on the thread of the call that made room, without the gate's lock).
  enum class Entry { Refused, Read, Queued };
  Entry enter(const void* call, std::function<void()> onReadable);
  // The call's message was read and parsed, or the call ended: its charge is given back and
  // queued calls are let read in arrival order. Idempotent.
  void leave(const void* call);

  std::uint64_t capBytes() const { return cap_; }
  std::uint64_t readCharge() const { return readCharge_; }
  // Bytes charged now, and the most ever charged at once.
  std::uint64_t bytesInUse() const;
  std::uint64_t peakBytes() const;

 private:
  enum class State { Queued, Reading };
  const std::uint64_t cap_, waitCharge_, readCharge_;
  mutable std::mutex mutex_;
  std::uint64_t used_ = 0, peak_ = 0;
  std::unordered_map<const void*, State> calls_;
  std::deque<std::pair<const void*, std::function<void()>>> queue_;
};

}  // namespace vkrot::service
