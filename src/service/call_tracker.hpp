// Every RPC from the moment its headers arrive (a gRPC server interceptor), so that the drain
// knows the calls that had begun before the signal, including those whose request message is
// still arriving: they run as usual, calls begun after it get UNAVAILABLE, and the drain waits
// for the former (up to --drain-timeout).
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <unordered_map>

#include <grpcpp/support/server_interceptor.h>

namespace vkrot::service {

class CallTracker {
 public:
  // The interceptor factory to give grpc::ServerBuilder (it refers to this tracker).
  std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface> factory();

  // From now on, calls that begin are refused.
  void beginDrain();
  // Whether the call of `context` began before beginDrain() (unknown calls: false once
  // draining, true before).
  bool beganBeforeDrain(const void* context) const;
  // Calls begun before the drain that have not ended.
  std::int64_t beforeDrainActive() const;
  // Every call that has begun and not ended.
  std::int64_t active() const;
  // When a call last began or ended (steady clock): a client just answered is likely to send
  // its next call soon.
  std::chrono::steady_clock::time_point lastActivity() const;

  // Returns whether it began before the drain (to give callEnded).
  bool callBegan(const void* context);
  void callEnded(const void* context, bool beforeDrain);

 private:
  mutable std::mutex mutex_;
  bool draining_ = false;
  // context -> whether its newest call began before the drain, and how many calls use it (a
  // context's address may be reused before the previous call's interceptor is gone).
  struct Entry {
    bool beforeDrain = true;
    int calls = 0;
  };
  std::unordered_map<const void*, Entry> calls_;
  std::int64_t beforeDrainActive_ = 0;
  std::int64_t active_ = 0;
  std::chrono::steady_clock::time_point lastActivity_{};
};

}  // namespace vkrot::service
