// The shared state behind vkrot::Future.
#pragma once

#include <condition_variable>
#include <exception>
#include <mutex>

#include "vkrot/future.hpp"

namespace vkrot::detail {

struct FutureState {
  enum class Status { Queued, Running, Done, Cancelled };

  std::mutex mutex;
  std::condition_variable changed;
  Status status = Status::Queued;
  std::exception_ptr error;

  // Queued -> Running; false when the call was cancelled first.
  bool start() {
    std::lock_guard lock(mutex);
    if (status != Status::Queued) return false;
    status = Status::Running;
    return true;
  }
  void finish(std::exception_ptr e) {
    {
      std::lock_guard lock(mutex);
      error = std::move(e);
      status = Status::Done;
    }
    changed.notify_all();
  }
  bool finished() const { return status == Status::Done || status == Status::Cancelled; }
};

}  // namespace vkrot::detail
