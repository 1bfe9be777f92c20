// The hard cap on memory held by messages not yet admitted (--max-pending-bytes). gRPC reads and
// assembles a unary message whole before a registered method sees it, so the service could not
// bound how many arrive at once. With the cap, the unary methods that carry points are served
// through gRPC's generic API (rotation_service.cpp) and a call's message is only read once the
// gate gives it room: before that a call holds at most its HTTP/2 flow-control window (the
// server announces a fixed one: no BDP probing), charged `waitCharge`; while its message is read
// and parsed, the most one can take (raw and parsed, gRPC's receive limit each), `readCharge`.
// The streaming RPCs read each chunk the same way (StreamReads): a stream is charged
// `readCharge` while a chunk is read and handed on, and `waitCharge` from its first read to its
// end otherwise (its client may send the next chunk's first bytes, up to the window, at any
// time). A call for which even `waitCharge` would pass the cap, or whose window with every other
// call's and one message being read would not fit (so that a queued call can always read once
// the calls reading are done), is refused at once; a stream only at its first read. Thread-safe.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>
#include <vector>

namespace vkrot::service {

class PendingGate {
 public:
  PendingGate(std::uint64_t capBytes, std::uint64_t waitCharge, std::uint64_t readCharge)
      : cap_(capBytes), waitCharge_(waitCharge), readCharge_(readCharge) {}

  // How a call entered: refused (the cap would be passed), free to read now, or queued (its
  // `onReadable` runs later, on the thread of the call that made room, without the gate's lock).
  // A call that holds (hold()) may enter again for its next message: it is never refused then.
  // A call queued or reading already is left as it is (Queued or Read returned).
  enum class Entry { Refused, Read, Queued };
  Entry enter(const void* call, std::function<void()> onReadable);
  // The call's message was read and handed on, and the call stays (a stream, which may read
  // again): its charge goes down to `waitCharge` and queued calls are let read. A call not
  // reading is left as it is.
  void hold(const void* call);
  // The call's message was read and parsed, or the call ended: its charge is given back and
  // queued calls are let read in arrival order. Idempotent.
  void leave(const void* call);

  // `observer(bytesInUse, peakBytes)` runs with each change, under the gate's lock (it must
  // not call the gate). Set before the gate is used.
  void observe(std::function<void(std::uint64_t, std::uint64_t)> observer) { observer_ = std::move(observer); }

  std::uint64_t capBytes() const { return cap_; }
  std::uint64_t readCharge() const { return readCharge_; }
  // The status message for a refused call (it names --max-pending-bytes and the cap).
  std::string refusalMessage() const;
  // Bytes charged now, the most ever charged at once, and the calls in the gate now.
  std::uint64_t bytesInUse() const;
  std::uint64_t peakBytes() const;
  std::size_t calls() const;

 private:
  enum class State { Queued, Reading, Holding };
  // Lets queued calls read while they fit (the lock held): their callbacks, to run unlocked.
  void admitQueued(std::vector<std::function<void()>>& readable);
  // The charge changed (the lock held): the peak and the observer follow.
  void charged();
  const std::uint64_t cap_, waitCharge_, readCharge_;
  mutable std::mutex mutex_;
  std::uint64_t used_ = 0, peak_ = 0;
  std::unordered_map<const void*, State> calls_;
  std::deque<std::pair<const void*, std::function<void()>>> queue_;
  std::function<void(std::uint64_t, std::uint64_t)> observer_;
};

// One stream's reads through a PendingGate (the streaming RPCs and TransformCloud). Before each
// StartRead the stream asks next(); once the chunk read is parsed and handed on (admitted to
// the queue, or written to the job), handedOn() gives its read charge back (its window's stays
// until close()). A stream waiting for room has no read outstanding, so it holds at most its
// flow-control window; the gate's callback starts its read then (`startRead`, on the thread of
// the call that made room). `startRead` is not called after cancel() or close() has returned,
// nor while either runs. Thread-safe. Without a gate (nullptr) every read starts at once.
class StreamReads {
 public:
  // `call` keys the stream in the gate (unique among the calls alive).
  StreamReads(PendingGate* gate, const void* call);
  ~StreamReads();
  StreamReads(const StreamReads&) = delete;
  StreamReads& operator=(const StreamReads&) = delete;

  // Read: start the read now. Waiting: `startRead` starts it later, unless the stream is
  // cancelled or closed first. Refused: end the stream with PendingGate::refusalMessage().
  // Stopped: the stream was cancelled or closed (the caller ends it if cancel() did not say so).
  enum class Next { Read, Waiting, Refused, Stopped };
  Next next(std::function<void()> startRead);
  // The chunk last read was parsed and handed on.
  void handedOn();
  // The client cancelled: the stream's charges are given back and it reads no more. True if it
  // was waiting for the gate (no read outstanding): the caller ends it then.
  bool cancel();
  // The stream reads no more (its input ended, or the call is done): its charges are given back.
  void close();

 private:
  enum class State { Idle, Entering, Fired, Waiting, Busy, Stopped };
  struct Shared {
    std::recursive_mutex mutex;  // recursive: gRPC may run a reaction inline in StartRead
    State state = State::Idle;
    std::function<void()> startRead;
  };
  PendingGate* gate_;
  const void* call_;
  std::shared_ptr<Shared> shared_;
};

}  // namespace vkrot::service
