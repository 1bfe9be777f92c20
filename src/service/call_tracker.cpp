#include "call_tracker.hpp"

namespace vkrot::service {
namespace {

class TrackingInterceptor final : public grpc::experimental::Interceptor {
 public:
  TrackingInterceptor(CallTracker& tracker, const void* context) : tracker_(tracker), context_(context) {
    beforeDrain_ = tracker_.callBegan(context_);
  }
  ~TrackingInterceptor() override { tracker_.callEnded(context_, beforeDrain_); }
  void Intercept(grpc::experimental::InterceptorBatchMethods* methods) override { methods->Proceed(); }

 private:
  CallTracker& tracker_;
  const void* context_;
  bool beforeDrain_ = true;
};

class TrackingFactory final : public grpc::experimental::ServerInterceptorFactoryInterface {
 public:
  explicit TrackingFactory(CallTracker& tracker) : tracker_(tracker) {}
  grpc::experimental::Interceptor* CreateServerInterceptor(grpc::experimental::ServerRpcInfo* info) override {
    return new TrackingInterceptor(tracker_, info->server_context());
  }

 private:
  CallTracker& tracker_;
};

}  // namespace

std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface> CallTracker::factory() {
  return std::make_unique<TrackingFactory>(*this);
}

void CallTracker::beginDrain() {
  std::lock_guard lock(mutex_);
  draining_ = true;
}

bool CallTracker::beganBeforeDrain(const void* context) const {
  std::lock_guard lock(mutex_);
  const auto it = calls_.find(context);
  return it == calls_.end() ? !draining_ : it->second.beforeDrain;
}

std::int64_t CallTracker::beforeDrainActive() const {
  std::lock_guard lock(mutex_);
  return beforeDrainActive_;
}

std::int64_t CallTracker::active() const {
  std::lock_guard lock(mutex_);
  return active_;
}

std::chrono::steady_clock::time_point CallTracker::lastActivity() const {
  std::lock_guard lock(mutex_);
  return lastActivity_;
}

bool CallTracker::callBegan(const void* context) {
  std::lock_guard lock(mutex_);
  lastActivity_ = std::chrono::steady_clock::now();
  Entry& e = calls_[context];
  e.beforeDrain = !draining_;
  ++e.calls;
  ++active_;
  if (e.beforeDrain) ++beforeDrainActive_;
  return e.beforeDrain;
}

void CallTracker::callEnded(const void* context, bool beforeDrain) {
  std::lock_guard lock(mutex_);
  lastActivity_ = std::chrono::steady_clock::now();
  --active_;
  if (beforeDrain) --beforeDrainActive_;
  const auto it = calls_.find(context);
  if (it != calls_.end() && --it->second.calls <= 0) calls_.erase(it);
}

}  // namespace vkrot::service
