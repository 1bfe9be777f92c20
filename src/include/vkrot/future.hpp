// vkrot::Future: the ticket of an asynchronous Engine call (Engine::rotateAsync and the other
// *Async methods).
#pragma once

#include <chrono>
#include <memory>

#include "vkrot/export.hpp"

VKROT_API_BEGIN
namespace vkrot {

namespace detail {
struct FutureState;
}

// The outcome of one asynchronous call. Copyable (copies share the call); a default-constructed
// Future has no call (valid() is false). Thread-safe: any thread may wait on or cancel it.
//
// Lifetime: the arrays passed to the call must stay alive, and unchanged where they are inputs,
// until the future is ready (or cancelled); the Engine must outlive it or be destroyed only
// after it is ready (~Engine waits for every call it accepted).
class Future {
 public:
  Future() = default;
  explicit Future(std::shared_ptr<detail::FutureState> state) : state_(std::move(state)) {}

  bool valid() const { return state_ != nullptr; }
  // Waits until the call has finished; throws its vkrot::Error if it failed (an invalid
  // argument, a device failure). Returns at once for a cancelled call.
  void wait() const;
  // Waits at most `timeout`; true when the call has finished (or was cancelled). Never throws
  // the call's error (wait() does).
  bool wait_for(std::chrono::nanoseconds timeout) const;
  // The call has finished (successfully or not) or was cancelled.
  bool ready() const;
  // Withdraws a call that has not started yet (not yet recorded or run): true if it will never
  // run and its output arrays are untouched; false if it has started or finished already.
  bool cancel();
  // cancel() succeeded.
  bool cancelled() const;

 private:
  std::shared_ptr<detail::FutureState> state_;
};

}  // namespace vkrot

VKROT_API_END
