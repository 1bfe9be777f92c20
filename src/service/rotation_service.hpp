// The RotationService implementation (gRPC callback API) and the state it shares: the one
// Engine (recreated after a device loss), the admission budget, the worker pool, the drain flag
// and the call counters.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include <grpcpp/generic/async_generic_service.h>
#include <grpcpp/grpcpp.h>

#include "admission.hpp"
#include "call_tracker.hpp"
#include "log.hpp"
#include "ops.hpp"
#include "pending_gate.hpp"
#include "service/metrics.hpp"
#include "service/regions.hpp"
#include "serve_options.hpp"
#include "vkrot/engine.hpp"
#include "vkrot/v1/rotation.grpc.pb.h"

namespace vkrot::service {

// What every call shares. Thread-safe.
class ServiceCore {
 public:
  ServiceCore(const ServeOptions& options, Logger& log);
  ~ServiceCore();

  const ServeOptions& options() const { return options_; }
  Logger& log() { return log_; }
  Admission& admission() { return admission_; }
  RegionRegistry& regions() { return regions_; }
  Metrics& metrics() { return *metrics_; }
  // The shared-memory access of a call from `peer` (grpc::ServerContextBase::peer()).
  SharedAccess accessOf(const std::string& peer) const {
    return SharedAccess{&regions_, peerOf ? peerOf(peer) : std::nullopt};
  }
  // Peer credentials of Unix-socket connections (set by the server from its listeners).
  std::function<std::optional<PeerIdentity>(std::string_view)> peerOf;
  // One finished call, for the metrics.
  void finished(std::string_view method, int code, double queueSeconds, double computeSeconds);
  WorkPool& pool() { return pool_; }

  // The Engine calls run on now (the same one until a device loss replaces it).
  std::shared_ptr<Engine> engine() const;
  // Creates the first Engine (throws vkrot::Error as Engine's constructor does).
  void start();
  // An engine call failed with VK_ERROR_DEVICE_LOST on `failed`: health NOT_SERVING, a new
  // Engine is made on a recovery thread, then SERVING again; if that fails, onFatal(code).
  void deviceLost(const std::shared_ptr<Engine>& failed);
  bool recovering() const { return recovering_.load(); }
  // Whether small unary calls run on gRPC's thread rather than a worker: on the CPU backends
  // (no batching to wait for), unless --test-call-delay-ms holds calls on the workers.
  bool runsSmallCallsInline() const { return inlineSmallCalls_.load(std::memory_order_relaxed); }

  // Health (set by the server once it is built): serving or not.
  std::function<void(bool)> setServing;
  // A failure the process cannot continue after (the exit code); set by the server.
  std::function<void(int)> onFatal;
  // The cap on messages being received (--max-pending-bytes), set by the server before it
  // starts; null without the flag. The streams read each chunk through it (StreamReads).
  PendingGate* pendingGate = nullptr;

  // Drain: calls begun from now on get UNAVAILABLE.
  void beginDrain();
  bool draining() const { return draining_.load(); }
  // Whether a call (its server context) must be refused because it began during the drain.
  bool refuseForDrain(const void* context) const {
    return draining_.load() && !tracker_.beganBeforeDrain(context);
  }
  CallTracker& tracker() { return tracker_; }
  // --drain-timeout has passed: even calls begun before the drain are refused from now on.
  std::atomic<bool> drainExpired{false};
  bool refuseForDrain(const void* context, bool /*admitting*/) const {
    return drainExpired.load() || refuseForDrain(context);
  }

  // Accepted calls not yet finished, and the totals of finished and refused ones.
  std::atomic<std::int64_t> inFlight{0};
  std::atomic<std::uint64_t> completed{0};
  std::atomic<std::uint64_t> refusedDraining{0};
  std::atomic<std::uint64_t> refusedFull{0};
  std::atomic<std::uint64_t> refusedPending{0};  // --max-pending-bytes would have been passed
  std::atomic<std::uint64_t> deviceLosses{0};
  std::atomic<std::uint64_t> expiredInQueue{0};    // deadline passed before a worker took it
  std::atomic<std::uint64_t> cancelledInQueue{0};  // cancelled before a worker took it

 private:
  EngineOptions engineOptions() const;
  // A new Engine for engineOptions(), its small-call batches observed in the metrics.
  std::shared_ptr<Engine> makeEngine() const;
  ServeOptions options_;
  Logger& log_;
  Admission admission_;
  RegionRegistry regions_;
  std::unique_ptr<Metrics> metrics_;
  WorkPool pool_;
  mutable std::mutex engineMutex_;
  std::shared_ptr<Engine> engine_;
  std::atomic<bool> recovering_{false};
  std::atomic<bool> inlineSmallCalls_{false};
  std::atomic<bool> draining_{false};
  CallTracker tracker_;
  std::thread recovery_;
};

// The service: unary calls are admitted, queued on the pool and finished from a worker;
// streams (stream_calls.cpp) run one request at a time each, in order.
class RotationServiceImpl final : public v1::RotationService::CallbackService {
 public:
  explicit RotationServiceImpl(ServiceCore& core) : core_(core) {}

  grpc::ServerUnaryReactor* Rotate(grpc::CallbackServerContext* ctx, const v1::RotateRequest* request,
                                   v1::PointsResponse* response) override;
  grpc::ServerUnaryReactor* Slerp(grpc::CallbackServerContext* ctx, const v1::SlerpRequest* request,
                                  v1::QuaternionsResponse* response) override;
  grpc::ServerUnaryReactor* Compose(grpc::CallbackServerContext* ctx, const v1::ComposeRequest* request,
                                    v1::QuaternionsResponse* response) override;
  grpc::ServerUnaryReactor* Transform(grpc::CallbackServerContext* ctx,
                                      const v1::TransformRequest* request,
                                      v1::PointsResponse* response) override;
  grpc::ServerUnaryReactor* Deskew(grpc::CallbackServerContext* ctx, const v1::DeskewRequest* request,
                                   v1::PointsResponse* response) override;
  grpc::ServerUnaryReactor* Info(grpc::CallbackServerContext* ctx, const v1::InfoRequest* request,
                                 v1::InfoResponse* response) override;
  grpc::ServerBidiReactor<v1::RotateRequest, v1::PointsResponse>* RotateStream(
      grpc::CallbackServerContext* ctx) override;
  grpc::ServerBidiReactor<v1::TransformRequest, v1::PointsResponse>* TransformStream(
      grpc::CallbackServerContext* ctx) override;
  grpc::ServerBidiReactor<v1::DeskewRequest, v1::PointsResponse>* DeskewStream(
      grpc::CallbackServerContext* ctx) override;
  grpc::ServerBidiReactor<v1::CloudChunk, v1::CloudOutput>* TransformCloud(
      grpc::CallbackServerContext* ctx) override;
  grpc::ServerUnaryReactor* RegisterRegion(grpc::CallbackServerContext* ctx,
                                           const v1::RegisterRegionRequest* request,
                                           v1::RegisterRegionResponse* response) override;
  grpc::ServerUnaryReactor* UnregisterRegion(grpc::CallbackServerContext* ctx,
                                             const v1::UnregisterRegionRequest* request,
                                             v1::UnregisterRegionResponse* response) override;
  grpc::ServerUnaryReactor* Empty(grpc::CallbackServerContext* ctx, const v1::EmptyRequest* request,
                                  v1::EmptyResponse* response) override;
  // Under --max-pending-bytes: Rotate, Slerp, Compose, Transform and Deskew become generic
  // methods, served by GatedUnaryService (call before the service is registered).
  void markPointMethodsGeneric();

 private:
  template <class Request, class Response, class Work>
  grpc::ServerUnaryReactor* unary(grpc::CallbackServerContext* ctx, const char* method,
                                  const Request* request, Response* response, Work work);
  ServiceCore& core_;
};

// The unary methods that carry points, under --max-pending-bytes: served through gRPC's generic
// API so that a call's message is only read once the PendingGate gives it room (pending_gate.hpp).
// Other unknown methods get UNIMPLEMENTED, as without it.
class GatedUnaryService final : public grpc::CallbackGenericService {
 public:
  GatedUnaryService(ServiceCore& core, PendingGate& gate) : core_(core), gate_(gate) {}
  grpc::ServerGenericBidiReactor* CreateReactor(grpc::GenericCallbackServerContext* ctx) override;

 private:
  ServiceCore& core_;
  PendingGate& gate_;
};

// The status for an exception thrown by an engine call (and, for a device loss, tells `core`).
grpc::Status statusOfCurrentException(ServiceCore& core, const std::shared_ptr<Engine>& engine);

}  // namespace vkrot::service
