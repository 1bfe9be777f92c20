#include "vkrot/future.hpp"

#include "engine/future_state.hpp"
#include "vkrot/error.hpp"

namespace vkrot {

namespace {
void requireValid(const std::shared_ptr<detail::FutureState>& state) {
  if (!state) throw Error(Error::Kind::InvalidArgument, "Future: no call (a default-constructed Future)");
}
}  // namespace

void Future::wait() const {
  requireValid(state_);
  std::unique_lock lock(state_->mutex);
  state_->changed.wait(lock, [&] { return state_->finished(); });
  if (state_->error) std::rethrow_exception(state_->error);
}

bool Future::wait_for(std::chrono::nanoseconds timeout) const {
  requireValid(state_);
  std::unique_lock lock(state_->mutex);
  return state_->changed.wait_for(lock, timeout, [&] { return state_->finished(); });
}

bool Future::ready() const {
  requireValid(state_);
  std::lock_guard lock(state_->mutex);
  return state_->finished();
}

bool Future::cancel() {
  requireValid(state_);
  {
    std::lock_guard lock(state_->mutex);
    if (state_->status != detail::FutureState::Status::Queued) return false;
    state_->status = detail::FutureState::Status::Cancelled;
  }
  state_->changed.notify_all();
  return true;
}

bool Future::cancelled() const {
  requireValid(state_);
  std::lock_guard lock(state_->mutex);
  return state_->status == detail::FutureState::Status::Cancelled;
}

}  // namespace vkrot
