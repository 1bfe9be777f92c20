#include "rotation_service.hpp"

#include <chrono>

#include "engine/engine_access.hpp"
#include "ops.hpp"
#include "vkrot/error.hpp"

namespace vkrot::service {
namespace {

constexpr std::int32_t kDeviceLost = -4;  // VK_ERROR_DEVICE_LOST

// The state a queued unary call shares with its reactor: whether it was started, cancelled or
// finished, and its place in the admission budget.
class CallControl {
 public:
  using Clock = std::chrono::steady_clock;
  CallControl(ServiceCore& core, grpc::ServerUnaryReactor* reactor, const char* method)
      : core_(core), reactor_(reactor), method_(method), arrived_(Clock::now()) {}

  void setTicket(Admission::Ticket ticket) {
    std::lock_guard lock(mutex_);
    ticket_ = std::move(ticket);
    accepted_ = true;
    core_.inFlight++;
  }
  // A worker takes the call: false if it was cancelled or finished meanwhile.
  bool start() {
    std::lock_guard lock(mutex_);
    if (phase_ != Phase::Queued) return false;
    phase_ = Phase::Running;
    started_ = Clock::now();
    return true;
  }
  // The client cancelled (or the deadline passed): a queued call gives its place back now.
  void cancelled() {
    {
      std::lock_guard lock(mutex_);
      if (phase_ != Phase::Queued) return;
      phase_ = Phase::Cancelled;
    }
    core_.cancelledInQueue++;
    finish(grpc::Status::CANCELLED);
  }
  void finish(const grpc::Status& status) {
    grpc::ServerUnaryReactor* reactor = nullptr;
    bool accepted = false;
    double queueSeconds = -1, computeSeconds = -1;
    {
      std::lock_guard lock(mutex_);
      if (finished_) return;
      finished_ = true;
      const auto now = Clock::now();
      if (phase_ == Phase::Running) {
        queueSeconds = std::chrono::duration<double>(started_ - arrived_).count();
        computeSeconds = std::chrono::duration<double>(now - started_).count();
      } else {
        queueSeconds = std::chrono::duration<double>(now - arrived_).count();
      }
      if (phase_ == Phase::Queued) phase_ = Phase::Cancelled;
      reactor = reactor_;
      accepted = accepted_;
      ticket_.release();
    }
    if (accepted) {
      core_.completed++;
      core_.inFlight--;
    } else {
      queueSeconds = -1;
    }
    core_.finished(method_, status.error_code(), queueSeconds, computeSeconds);
    reactor->Finish(status);
  }

 private:
  enum class Phase { Queued, Running, Cancelled };
  ServiceCore& core_;
  grpc::ServerUnaryReactor* reactor_;
  std::mutex mutex_;
  const char* method_;
  Clock::time_point arrived_, started_;
  Phase phase_ = Phase::Queued;
  bool finished_ = false;
  bool accepted_ = false;
  Admission::Ticket ticket_;
};

class UnaryCall final : public grpc::ServerUnaryReactor {
 public:
  UnaryCall(ServiceCore& core, const char* method)
      : control(std::make_shared<CallControl>(core, this, method)) {}
  void OnCancel() override { control->cancelled(); }
  void OnDone() override { delete this; }
  std::shared_ptr<CallControl> control;
};


}  // namespace

ServiceCore::ServiceCore(const ServeOptions& options, Logger& log)
    : options_(options),
      log_(log),
      admission_(options.maxQueueBytes),
      regions_(options.maxRegions, std::uint64_t(1) << 40),
      metrics_(std::make_unique<Metrics>(options.metricsListen)),
      pool_(options.workers) {
  metrics_->setEngineStats([this] {
    const std::shared_ptr<Engine> e = engine();
    return e ? e->stats() : EngineStats{};
  });
}

void ServiceCore::finished(std::string_view method, int code, double queueSeconds, double computeSeconds) {
  metrics_->requestFinished(method, code, queueSeconds, computeSeconds);
  metrics_->queueDepth(admission_.requests(), static_cast<std::int64_t>(admission_.bytesInUse()));
}

ServiceCore::~ServiceCore() {
  pool_.stop();
  if (recovery_.joinable()) recovery_.join();
}

EngineOptions ServiceCore::engineOptions() const {
  EngineOptions o;
  o.backend = options_.backend;
  o.device = options_.device;
  o.maxBatchDelay = std::chrono::microseconds(options_.maxBatchDelayUs);
  // The server's one Engine owns its device: after a device loss the new Engine gets a fresh
  // one rather than the process-wide shared device that was lost.
  o.shareDevice = false;
  return o;
}

std::shared_ptr<Engine> ServiceCore::makeEngine() const {
  auto engine = std::make_shared<Engine>(engineOptions());
  // vkrot_batch_size: the batches of small calls the Vulkan runtime forms (concurrent small
  // calls from any clients packed into one submit). The CPU backends run each call alone.
  if (gpu::Runtime* runtime = EngineAccess::runtime(*engine)) {
    Metrics* metrics = metrics_.get();
    runtime->setSmallBatchObserver([metrics](std::size_t calls) { metrics->batchSize(calls); });
  }
  return engine;
}

void ServiceCore::start() {
  auto engine = makeEngine();
  std::lock_guard lock(engineMutex_);
  engine_ = std::move(engine);
}

std::shared_ptr<Engine> ServiceCore::engine() const {
  std::lock_guard lock(engineMutex_);
  return engine_;
}

void ServiceCore::beginDrain() {
  tracker_.beginDrain();
  draining_ = true;
  if (setServing) setServing(false);
}

void ServiceCore::deviceLost(const std::shared_ptr<Engine>& failed) {
  std::lock_guard lock(engineMutex_);
  if (engine_ != failed || recovering_) return;
  recovering_ = true;
  deviceLosses++;
  if (setServing) setServing(false);
  log_.write(LogLine("device-lost").add("action", "recreating the engine"));
  if (recovery_.joinable()) recovery_.join();
  recovery_ = std::thread([this] {
    try {
      if (options_.testFailRecreate) throw Error(Error::Kind::NoDevice, "--test-fail-recreate: no device");
      auto fresh = makeEngine();
      const std::string description = fresh->describe();
      {
        std::lock_guard inner(engineMutex_);
        engine_ = std::move(fresh);
      }
      recovering_ = false;
      log_.write(LogLine("device-recovered").add("description", description));
      if (setServing && !draining_) setServing(true);
    } catch (const std::exception& e) {
      log_.write(LogLine("fatal").add("message", std::string("the engine cannot be recreated: ") + e.what()));
      if (onFatal) onFatal(4);
    }
  });
}

grpc::Status statusOfCurrentException(ServiceCore& core, const std::shared_ptr<Engine>& engine) {
  try {
    throw;
  } catch (const StatusError& e) {
    return grpc::Status(static_cast<grpc::StatusCode>(e.code), e.message);
  } catch (const Error& e) {
    switch (e.kind()) {
      case Error::Kind::InvalidArgument:
      case Error::Kind::Input: return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, e.what());
      case Error::Kind::Vulkan:
        if (e.vkResult() == kDeviceLost) {
          core.deviceLost(engine);
          return grpc::Status(grpc::StatusCode::UNAVAILABLE,
                              std::string("device lost (the engine is being recreated): ") + e.what());
        }
        return grpc::Status(grpc::StatusCode::INTERNAL, e.what());
      case Error::Kind::NoDevice: return grpc::Status(grpc::StatusCode::UNAVAILABLE, e.what());
      case Error::Kind::Io: return grpc::Status(grpc::StatusCode::INTERNAL, e.what());
    }
    return grpc::Status(grpc::StatusCode::INTERNAL, e.what());
  } catch (const std::bad_alloc&) {
    return grpc::Status(grpc::StatusCode::RESOURCE_EXHAUSTED, "out of memory");
  } catch (const std::exception& e) {
    return grpc::Status(grpc::StatusCode::INTERNAL, e.what());
  }
}

template <class Request, class Response, class Work>
grpc::ServerUnaryReactor* RotationServiceImpl::unary(grpc::CallbackServerContext* ctx,
                                                     const char* method, const Request* request,
                                                     Response* response, Work work) {
  auto* call = new UnaryCall(core_, method);
  std::shared_ptr<CallControl> control = call->control;
  if (core_.refuseForDrain(ctx, true)) {
    core_.refusedDraining++;
    control->finish(grpc::Status(grpc::StatusCode::UNAVAILABLE, "the server is shutting down"));
    return call;
  }
  if (core_.recovering()) {
    control->finish(grpc::Status(grpc::StatusCode::UNAVAILABLE,
                                 "the device was lost and the engine is being recreated; retry"));
    return call;
  }
  const std::uint64_t size = request->ByteSizeLong();
  if (size > core_.options().maxMessageBytes) {
    control->finish(grpc::Status(
        grpc::StatusCode::RESOURCE_EXHAUSTED,
        "request of " + std::to_string(size) + " bytes is larger than --max-message-bytes (" +
            std::to_string(core_.options().maxMessageBytes) +
            "): raise --max-message-bytes or use the streaming RPC"));
    return call;
  }
  // The request and the response it makes (about as large).
  std::optional<Admission::Ticket> ticket = core_.admission().tryAdmit(2 * size + 256);
  if (!ticket) {
    core_.refusedFull++;
    control->finish(grpc::Status(
        grpc::StatusCode::RESOURCE_EXHAUSTED,
        "the server's queue is full (--max-queue-bytes " + std::to_string(core_.admission().maxBytes()) +
            "): retry later"));
    return call;
  }
  control->setTicket(std::move(*ticket));
  core_.metrics().queueDepth(core_.admission().requests(), static_cast<std::int64_t>(core_.admission().bytesInUse()));
  ServiceCore& core = core_;
  const SharedAccess access = core_.accessOf(ctx->peer());
  core_.pool().submit(Task{
      [control, ctx, request, response, work, access, &core] {
        if (!control->start()) return;
        if (ctx->IsCancelled()) {
          core.cancelledInQueue++;
          control->finish(grpc::Status::CANCELLED);
          return;
        }
        if (std::chrono::system_clock::now() > ctx->deadline()) {
          core.expiredInQueue++;
          control->finish(grpc::Status(grpc::StatusCode::DEADLINE_EXCEEDED,
                                       "the deadline passed while the request was queued; not run"));
          return;
        }
        if (core.options().testCallDelay.count() > 0) std::this_thread::sleep_for(core.options().testCallDelay);
        std::shared_ptr<Engine> engine = core.engine();
        grpc::Status status;
        try {
          work(*engine, *request, response, access);
          core.metrics().pointsProcessed(response->count());
        } catch (...) {
          status = statusOfCurrentException(core, engine);
        }
        control->finish(status);
      },
      [control] {
        control->finish(grpc::Status(grpc::StatusCode::UNAVAILABLE,
                                     "the server is shutting down (--drain-timeout passed before "
                                     "the request ran)"));
      }});
  return call;
}

grpc::ServerUnaryReactor* RotationServiceImpl::Rotate(grpc::CallbackServerContext* ctx,
                                                      const v1::RotateRequest* request,
                                                      v1::PointsResponse* response) {
  return unary(ctx, "Rotate", request, response, [](Engine& e, const auto& r, auto* out, const SharedAccess& a) { runRotate(e, r, out, a); });
}

grpc::ServerUnaryReactor* RotationServiceImpl::Slerp(grpc::CallbackServerContext* ctx,
                                                     const v1::SlerpRequest* request,
                                                     v1::QuaternionsResponse* response) {
  return unary(ctx, "Slerp", request, response, [](Engine& e, const auto& r, auto* out, const SharedAccess&) { runSlerp(e, r, out); });
}

grpc::ServerUnaryReactor* RotationServiceImpl::Compose(grpc::CallbackServerContext* ctx,
                                                       const v1::ComposeRequest* request,
                                                       v1::QuaternionsResponse* response) {
  return unary(ctx, "Compose", request, response, [](Engine& e, const auto& r, auto* out, const SharedAccess&) { runCompose(e, r, out); });
}

grpc::ServerUnaryReactor* RotationServiceImpl::Transform(grpc::CallbackServerContext* ctx,
                                                         const v1::TransformRequest* request,
                                                         v1::PointsResponse* response) {
  return unary(ctx, "Transform", request, response, [](Engine& e, const auto& r, auto* out, const SharedAccess& a) { runTransform(e, r, out, a); });
}

grpc::ServerUnaryReactor* RotationServiceImpl::Deskew(grpc::CallbackServerContext* ctx,
                                                      const v1::DeskewRequest* request,
                                                      v1::PointsResponse* response) {
  return unary(ctx, "Deskew", request, response, [](Engine& e, const auto& r, auto* out, const SharedAccess& a) { runDeskew(e, r, out, a); });
}

grpc::ServerUnaryReactor* RotationServiceImpl::Empty(grpc::CallbackServerContext* ctx,
                                                     const v1::EmptyRequest*, v1::EmptyResponse*) {
  grpc::ServerUnaryReactor* reactor = ctx->DefaultReactor();
  reactor->Finish(core_.refuseForDrain(ctx) ? grpc::Status(grpc::StatusCode::UNAVAILABLE, "the server is shutting down")
                                   : grpc::Status::OK);
  return reactor;
}

}  // namespace vkrot::service
