#include "rotation_service.hpp"

#include <chrono>
#include <functional>
#include <mutex>
#include <string_view>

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
  // `end` ends the call with its status (a unary reactor's Finish, or a generic call's write).
  CallControl(ServiceCore& core, std::function<void(const grpc::Status&)> end, const char* method)
      : core_(core), end_(std::move(end)), method_(method), arrived_(Clock::now()) {}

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
  // Whether the call has ended (finish ran).
  bool ended() {
    std::lock_guard lock(mutex_);
    return finished_;
  }
  void finish(const grpc::Status& status) {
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
    end_(status);
  }

 private:
  enum class Phase { Queued, Running, Cancelled };
  ServiceCore& core_;
  std::function<void(const grpc::Status&)> end_;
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
      : control(std::make_shared<CallControl>(core, [this](const grpc::Status& s) { Finish(s); }, method)) {}
  void OnCancel() override { control->cancelled(); }
  void OnDone() override { delete this; }
  std::shared_ptr<CallControl> control;
};


}  // namespace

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

namespace {

// The largest request that may run on gRPC's thread (ServiceCore::runsSmallCallsInline).
constexpr std::uint64_t kInlineRequestBytes = 64 * 1024;

// Whether `request` names a shared-memory region (its peer's credentials are needed then).
template <class Request>
bool usesSharedMemory(const Request& request) {
  if constexpr (requires { request.has_shared_times(); }) {
    return request.has_shared() || request.has_shared_times();
  } else if constexpr (requires { request.has_shared(); }) {
    return request.has_shared();
  } else {
    return false;
  }
}

// A decoded unary request from its start: refused (drain, recovery, too large, queue full) or
// admitted and queued on the pool; `control` ends the call. `request` and `response` live until
// then.
template <class Request, class Response, class Work>
void admitAndQueue(ServiceCore& core, grpc::CallbackServerContext* ctx,
                   const std::shared_ptr<CallControl>& control, const Request* request,
                   Response* response, Work work) {
  if (core.refuseForDrain(ctx, true)) {
    core.refusedDraining++;
    control->finish(grpc::Status(grpc::StatusCode::UNAVAILABLE, "the server is shutting down"));
    return;
  }
  if (core.recovering()) {
    control->finish(grpc::Status(grpc::StatusCode::UNAVAILABLE,
                                 "the device was lost and the engine is being recreated; retry"));
    return;
  }
  const std::uint64_t size = request->ByteSizeLong();
  if (size > core.options().maxMessageBytes) {
    control->finish(grpc::Status(
        grpc::StatusCode::RESOURCE_EXHAUSTED,
        "request of " + std::to_string(size) + " bytes is larger than --max-message-bytes (" +
            std::to_string(core.options().maxMessageBytes) +
            "): raise --max-message-bytes or use the streaming RPC"));
    return;
  }
  // The request and the response it makes (about as large).
  std::optional<Admission::Ticket> ticket = core.admission().tryAdmit(2 * size + 256);
  if (!ticket) {
    core.refusedFull++;
    control->finish(grpc::Status(
        grpc::StatusCode::RESOURCE_EXHAUSTED,
        "the server's queue is full (--max-queue-bytes " + std::to_string(core.admission().maxBytes()) +
            "): retry later"));
    return;
  }
  control->setTicket(std::move(*ticket));
  core.metrics().queueDepth(core.admission().requests(), static_cast<std::int64_t>(core.admission().bytesInUse()));
  // The peer's credentials only for a request that names a shared-memory region.
  const SharedAccess access = usesSharedMemory(*request) ? core.accessOf(ctx->peer()) : SharedAccess{&core.regions(), std::nullopt};
  auto run = [control, ctx, request, response, work, access, &core] {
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
          // gRPC gives the handler its request as const, but owns it (not const) and only frees
          // it after the call ends: the point calls take its point bytes for the response.
          work(*engine, *const_cast<Request*>(request), response, access);
          core.metrics().pointsProcessed(response->count());
        } catch (...) {
          status = statusOfCurrentException(core, engine);
        }
        control->finish(status);
      };
  // On the CPU backends (which do not batch calls) a small request runs here on gRPC's thread:
  // handing it to a worker and back costs two thread wake-ups, more than its compute.
  if (size <= kInlineRequestBytes && core.runsSmallCallsInline()) {
    run();
    return;
  }
  core.pool().submit(Task{std::move(run), [control] {
                            control->finish(grpc::Status(grpc::StatusCode::UNAVAILABLE,
                                                         "the server is shutting down (--drain-timeout passed before "
                                                         "the request ran)"));
                          }});
}

}  // namespace

template <class Request, class Response, class Work>
grpc::ServerUnaryReactor* RotationServiceImpl::unary(grpc::CallbackServerContext* ctx,
                                                     const char* method, const Request* request,
                                                     Response* response, Work work) {
  auto* call = new UnaryCall(core_, method);
  admitAndQueue(core_, ctx, call->control, request, response, std::move(work));
  return call;
}

grpc::ServerUnaryReactor* RotationServiceImpl::Rotate(grpc::CallbackServerContext* ctx,
                                                      const v1::RotateRequest* request,
                                                      v1::PointsResponse* response) {
  return unary(ctx, "Rotate", request, response, [](Engine& e, auto& r, auto* out, const SharedAccess& a) { runRotate(e, r, out, a); });
}

grpc::ServerUnaryReactor* RotationServiceImpl::Slerp(grpc::CallbackServerContext* ctx,
                                                     const v1::SlerpRequest* request,
                                                     v1::QuaternionsResponse* response) {
  return unary(ctx, "Slerp", request, response, [](Engine& e, auto& r, auto* out, const SharedAccess&) { runSlerp(e, r, out); });
}

grpc::ServerUnaryReactor* RotationServiceImpl::Compose(grpc::CallbackServerContext* ctx,
                                                       const v1::ComposeRequest* request,
                                                       v1::QuaternionsResponse* response) {
  return unary(ctx, "Compose", request, response, [](Engine& e, auto& r, auto* out, const SharedAccess&) { runCompose(e, r, out); });
}

grpc::ServerUnaryReactor* RotationServiceImpl::Transform(grpc::CallbackServerContext* ctx,
                                                         const v1::TransformRequest* request,
                                                         v1::PointsResponse* response) {
  return unary(ctx, "Transform", request, response, [](Engine& e, auto& r, auto* out, const SharedAccess& a) { runTransform(e, r, out, a); });
}

grpc::ServerUnaryReactor* RotationServiceImpl::Deskew(grpc::CallbackServerContext* ctx,
                                                      const v1::DeskewRequest* request,
                                                      v1::PointsResponse* response) {
  return unary(ctx, "Deskew", request, response, [](Engine& e, auto& r, auto* out, const SharedAccess& a) { runDeskew(e, r, out, a); });
}

grpc::ServerUnaryReactor* RotationServiceImpl::Empty(grpc::CallbackServerContext* ctx,
                                                     const v1::EmptyRequest*, v1::EmptyResponse*) {
  grpc::ServerUnaryReactor* reactor = ctx->DefaultReactor();
  reactor->Finish(core_.refuseForDrain(ctx) ? grpc::Status(grpc::StatusCode::UNAVAILABLE, "the server is shutting down")
                                   : grpc::Status::OK);
  return reactor;
}

}  // namespace vkrot::service

namespace vkrot::service {
namespace {

// One call to a gated method (GatedUnaryService): it enters the PendingGate, reads its message
// once the gate lets it, parses it (the raw bytes freed, the gate's charge given back), then
// runs as a registered unary call does (admitAndQueue); the response is written with the status.
template <class Request, class Response, class Work>
class GatedCall final : public grpc::ServerGenericBidiReactor {
 public:
  GatedCall(ServiceCore& core, PendingGate& gate, grpc::CallbackServerContext* ctx, const char* method, Work work)
      : core_(core),
        gate_(gate),
        ctx_(ctx),
        work_(std::move(work)),
        control_(std::make_shared<CallControl>(core, [this](const grpc::Status& s) { end(s); }, method)),
        life_(std::make_shared<Life>()) {
    life_->call = this;
  }

  void begin() {
    std::shared_ptr<Life> life = life_;
    const PendingGate::Entry entry = gate_.enter(this, [life] {
      std::lock_guard lock(life->mutex);
      if (life->call != nullptr) life->call->read();
    });
    switch (entry) {
      case PendingGate::Entry::Refused:
        core_.refusedPending++;
        control_->finish(grpc::Status(grpc::StatusCode::RESOURCE_EXHAUSTED, gate_.refusalMessage()));
        return;
      case PendingGate::Entry::Read: read(); return;
      case PendingGate::Entry::Queued: return;
    }
  }
  void OnReadDone(bool ok) override {
    if (!ok) {
      gate_.leave(this);
      control_->finish(grpc::Status(grpc::StatusCode::CANCELLED, "the request message was not received"));
      return;
    }
    const grpc::Status parsed = grpc::SerializationTraits<Request>::Deserialize(&in_, &request_);
    in_.Clear();
    gate_.leave(this);
    if (!parsed.ok()) {
      control_->finish(grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                                    "the request message cannot be parsed: " + parsed.error_message()));
      return;
    }
    if (control_->ended()) return;
    admitAndQueue(core_, ctx_, control_, &request_, &response_, work_);
  }
  void OnCancel() override {
    gate_.leave(this);
    control_->cancelled();
  }
  void OnDone() override {
    {
      std::lock_guard lock(life_->mutex);
      life_->call = nullptr;
    }
    gate_.leave(this);
    delete this;
  }

 private:
  // Whether the call still exists, for the gate's deferred read (recursive: gRPC may run the
  // call's reactions, to OnDone, inline in StartRead).
  struct Life {
    std::recursive_mutex mutex;
    GatedCall* call = nullptr;
  };
  void read() {
    if (!control_->ended()) StartRead(&in_);
  }
  void end(const grpc::Status& status) {
    if (!status.ok()) {
      Finish(status);
      return;
    }
    bool ownBuffer = false;
    const grpc::Status serialized = grpc::SerializationTraits<Response>::Serialize(response_, &out_, &ownBuffer);
    if (!serialized.ok()) {
      Finish(serialized);
      return;
    }
    StartWriteAndFinish(&out_, grpc::WriteOptions(), grpc::Status::OK);
  }

  ServiceCore& core_;
  PendingGate& gate_;
  grpc::CallbackServerContext* ctx_;
  Work work_;
  std::shared_ptr<CallControl> control_;
  std::shared_ptr<Life> life_;
  grpc::ByteBuffer in_, out_;
  Request request_;
  Response response_;
};

template <class Request, class Response, class Work>
grpc::ServerGenericBidiReactor* startGated(ServiceCore& core, PendingGate& gate, grpc::CallbackServerContext* ctx,
                                           const char* method, Work work) {
  auto* call = new GatedCall<Request, Response, Work>(core, gate, ctx, method, std::move(work));
  call->begin();
  return call;
}

}  // namespace

void RotationServiceImpl::markPointMethodsGeneric() {
  // The generated service's methods in the proto's order: Rotate, Slerp, Compose, Transform,
  // Deskew first.
  for (int i = 0; i < 5; ++i) MarkMethodGeneric(i);
}

grpc::ServerGenericBidiReactor* GatedUnaryService::CreateReactor(grpc::GenericCallbackServerContext* ctx) {
  constexpr std::string_view kPrefix = "/vkrot.v1.RotationService/";
  std::string_view name = ctx->method();
  if (name.starts_with(kPrefix)) {
    name.remove_prefix(kPrefix.size());
    if (name == "Rotate") {
      return startGated<v1::RotateRequest, v1::PointsResponse>(
          core_, gate_, ctx, "Rotate", [](Engine& e, auto& r, auto* out, const SharedAccess& a) { runRotate(e, r, out, a); });
    }
    if (name == "Slerp") {
      return startGated<v1::SlerpRequest, v1::QuaternionsResponse>(
          core_, gate_, ctx, "Slerp", [](Engine& e, auto& r, auto* out, const SharedAccess&) { runSlerp(e, r, out); });
    }
    if (name == "Compose") {
      return startGated<v1::ComposeRequest, v1::QuaternionsResponse>(
          core_, gate_, ctx, "Compose", [](Engine& e, auto& r, auto* out, const SharedAccess&) { runCompose(e, r, out); });
    }
    if (name == "Transform") {
      return startGated<v1::TransformRequest, v1::PointsResponse>(
          core_, gate_, ctx, "Transform", [](Engine& e, auto& r, auto* out, const SharedAccess& a) { runTransform(e, r, out, a); });
    }
    if (name == "Deskew") {
      return startGated<v1::DeskewRequest, v1::PointsResponse>(
          core_, gate_, ctx, "Deskew", [](Engine& e, auto& r, auto* out, const SharedAccess& a) { runDeskew(e, r, out, a); });
    }
  }
  return grpc::CallbackGenericService::CreateReactor(ctx);
}

}  // namespace vkrot::service
