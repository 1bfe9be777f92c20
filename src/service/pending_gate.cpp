#include "pending_gate.hpp"

#include <algorithm>
#include <vector>

namespace vkrot::service {

PendingGate::Entry PendingGate::enter(const void* call, std::function<void()> onReadable) {
  std::lock_guard lock(mutex_);
  if (queue_.empty() && used_ + readCharge_ <= cap_) {
    used_ += readCharge_;
    peak_ = std::max(peak_, used_);
    calls_[call] = State::Reading;
    return Entry::Read;
  }
  if (used_ + waitCharge_ > cap_) return Entry::Refused;
  used_ += waitCharge_;
  peak_ = std::max(peak_, used_);
  calls_[call] = State::Queued;
  queue_.emplace_back(call, std::move(onReadable));
  return Entry::Queued;
}

void PendingGate::leave(const void* call) {
  std::vector<std::function<void()>> readable;
  {
    std::lock_guard lock(mutex_);
    const auto it = calls_.find(call);
    if (it == calls_.end()) return;
    if (it->second == State::Reading) {
      used_ -= readCharge_;
    } else {
      used_ -= waitCharge_;
      queue_.erase(std::find_if(queue_.begin(), queue_.end(), [call](const auto& q) { return q.first == call; }));
    }
    calls_.erase(it);
    while (!queue_.empty() && used_ - waitCharge_ + readCharge_ <= cap_) {
      used_ = used_ - waitCharge_ + readCharge_;
      peak_ = std::max(peak_, used_);
      calls_[queue_.front().first] = State::Reading;
      readable.push_back(std::move(queue_.front().second));
      queue_.pop_front();
    }
  }
  for (auto& f : readable) f();
}

std::uint64_t PendingGate::bytesInUse() const {
  std::lock_guard lock(mutex_);
  return used_;
}

std::uint64_t PendingGate::peakBytes() const {
  std::lock_guard lock(mutex_);
  return peak_;
}

}  // namespace vkrot::service
