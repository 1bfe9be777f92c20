#include "pending_gate.hpp"

#include <algorithm>
#include <vector>

namespace vkrot::service {

PendingGate::Entry PendingGate::enter(const void* call, std::function<void()> onReadable) {
  std::lock_guard lock(mutex_);
  const auto it = calls_.find(call);
  if (it != calls_.end()) {
    if (it->second == State::Reading) return Entry::Read;
    if (it->second == State::Queued) return Entry::Queued;
    // A stream's next message: its window's charge becomes a read's or a queued call's.
    if (queue_.empty() && used_ - waitCharge_ + readCharge_ <= cap_) {
      used_ = used_ - waitCharge_ + readCharge_;
      charged();
      it->second = State::Reading;
      return Entry::Read;
    }
    it->second = State::Queued;
    queue_.emplace_back(call, std::move(onReadable));
    return Entry::Queued;
  }
  // With this call, every call's window and one message being read must fit: then once no call
  // is reading, the first queued one can (each call holds at least its window).
  if (calls_.size() * waitCharge_ + readCharge_ > cap_) return Entry::Refused;
  if (queue_.empty() && used_ + readCharge_ <= cap_) {
    used_ += readCharge_;
    charged();
    calls_[call] = State::Reading;
    return Entry::Read;
  }
  if (used_ + waitCharge_ > cap_) return Entry::Refused;
  used_ += waitCharge_;
  charged();
  calls_[call] = State::Queued;
  queue_.emplace_back(call, std::move(onReadable));
  return Entry::Queued;
}

void PendingGate::admitQueued(std::vector<std::function<void()>>& readable) {
  while (!queue_.empty() && used_ - waitCharge_ + readCharge_ <= cap_) {
    used_ = used_ - waitCharge_ + readCharge_;
    charged();
    calls_[queue_.front().first] = State::Reading;
    readable.push_back(std::move(queue_.front().second));
    queue_.pop_front();
  }
}

void PendingGate::hold(const void* call) {
  std::vector<std::function<void()>> readable;
  {
    std::lock_guard lock(mutex_);
    const auto it = calls_.find(call);
    if (it == calls_.end() || it->second != State::Reading) return;
    used_ = used_ - readCharge_ + waitCharge_;
    it->second = State::Holding;
    admitQueued(readable);
    charged();
  }
  for (auto& f : readable) f();
}

void PendingGate::leave(const void* call) {
  std::vector<std::function<void()>> readable;
  {
    std::lock_guard lock(mutex_);
    const auto it = calls_.find(call);
    if (it == calls_.end()) return;
    switch (it->second) {
      case State::Reading: used_ -= readCharge_; break;
      case State::Holding: used_ -= waitCharge_; break;
      case State::Queued:
        used_ -= waitCharge_;
        queue_.erase(std::find_if(queue_.begin(), queue_.end(), [call](const auto& q) { return q.first == call; }));
        break;
    }
    calls_.erase(it);
    admitQueued(readable);
    charged();
  }
  for (auto& f : readable) f();
}

void PendingGate::charged() {
  peak_ = std::max(peak_, used_);
  if (observer_) observer_(used_, peak_);
}

std::string PendingGate::refusalMessage() const {
  return "messages being received would pass --max-pending-bytes (" + std::to_string(cap_) +
         "): retry later, or raise --max-pending-bytes";
}

std::uint64_t PendingGate::bytesInUse() const {
  std::lock_guard lock(mutex_);
  return used_;
}

std::uint64_t PendingGate::peakBytes() const {
  std::lock_guard lock(mutex_);
  return peak_;
}

std::size_t PendingGate::calls() const {
  std::lock_guard lock(mutex_);
  return calls_.size();
}

StreamReads::StreamReads(PendingGate* gate, const void* call)
    : gate_(gate), call_(call), shared_(std::make_shared<Shared>()) {}

StreamReads::~StreamReads() { close(); }

// The gate is never called with the stream's lock held (its callbacks take other streams'
// locks); a stream closed or cancelled while it entered leaves again.
StreamReads::Next StreamReads::next(std::function<void()> startRead) {
  std::shared_ptr<Shared> s = shared_;
  {
    std::lock_guard lock(s->mutex);
    if (s->state == State::Stopped) return Next::Stopped;
    if (gate_ == nullptr) {
      s->state = State::Busy;
      return Next::Read;
    }
    s->state = State::Entering;
    s->startRead = std::move(startRead);
  }
  const PendingGate::Entry entry = gate_->enter(call_, [s] {
    std::lock_guard lock(s->mutex);
    if (s->state == State::Entering) {
      s->state = State::Fired;  // next() has not returned yet: it says Read
    } else if (s->state == State::Waiting) {
      s->state = State::Busy;
      const std::function<void()> start = s->startRead;  // a copy: cancel() may clear it meanwhile
      if (start) start();
    }
  });
  std::unique_lock lock(s->mutex);
  if (s->state == State::Stopped) {
    lock.unlock();
    gate_->leave(call_);
    return Next::Stopped;
  }
  switch (entry) {
    case PendingGate::Entry::Refused: s->state = State::Idle; return Next::Refused;
    case PendingGate::Entry::Read: s->state = State::Busy; return Next::Read;
    case PendingGate::Entry::Queued: break;
  }
  if (s->state == State::Fired) {
    s->state = State::Busy;
    return Next::Read;
  }
  s->state = State::Waiting;
  return Next::Waiting;
}

void StreamReads::handedOn() {
  {
    std::lock_guard lock(shared_->mutex);
    if (shared_->state == State::Stopped || gate_ == nullptr) return;
  }
  gate_->hold(call_);
}

bool StreamReads::cancel() {
  State was;
  {
    std::lock_guard lock(shared_->mutex);
    was = shared_->state;
    shared_->state = State::Stopped;
    shared_->startRead = nullptr;
  }
  if (gate_ != nullptr && was != State::Stopped) gate_->leave(call_);
  return was == State::Waiting;
}

void StreamReads::close() { cancel(); }

}  // namespace vkrot::service
