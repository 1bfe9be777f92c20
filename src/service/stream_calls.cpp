// The streaming RPCs (RotateStream, TransformStream, DeskewStream): response i answers request
// i. One request at a time per stream is read, admitted (its place in --max-queue-bytes), run
// on the worker pool and written back before the next is read, so a stream holds at most one
// request and one response whatever its length. A bad request ends the stream with its status,
// the message prefixed with the request's index.
#include <chrono>
#include <thread>

#include "ops.hpp"
#include "rotation_service.hpp"

namespace vkrot::service {
namespace {

template <class Request>
using RunFn = void (*)(Engine&, const Request&, v1::PointsResponse*, const SharedAccess&);

template <class Request>
class StreamCall final : public grpc::ServerBidiReactor<Request, v1::PointsResponse> {
 public:
  StreamCall(ServiceCore& core, grpc::CallbackServerContext* ctx, RunFn<Request> run)
      : core_(core), ctx_(ctx), run_(run), access_(core.accessOf(ctx->peer())) {
    if (core_.refuseForDrain(ctx)) {
      core_.refusedDraining++;
      this->Finish(grpc::Status(grpc::StatusCode::UNAVAILABLE, "the server is shutting down"));
      return;
    }
    this->StartRead(&request_);
  }

  void OnReadDone(bool ok) override {
    if (!ok) {  // the client half-closed: every request was answered
      this->Finish(grpc::Status::OK);
      return;
    }
    const std::string where = "request " + std::to_string(index_) + ": ";
    if (core_.drainExpired) {
      this->Finish(grpc::Status(grpc::StatusCode::UNAVAILABLE, where + "the server is shutting down (--drain-timeout passed)"));
      return;
    }
    if (core_.recovering()) {
      this->Finish(grpc::Status(grpc::StatusCode::UNAVAILABLE,
                                where + "the device was lost and the engine is being recreated; retry"));
      return;
    }
    const std::uint64_t size = request_.ByteSizeLong();
    if (size > core_.options().maxMessageBytes) {
      this->Finish(grpc::Status(grpc::StatusCode::RESOURCE_EXHAUSTED,
                                where + std::to_string(size) + " bytes, more than --max-message-bytes (" +
                                    std::to_string(core_.options().maxMessageBytes) + "): send smaller chunks"));
      return;
    }
    std::optional<Admission::Ticket> ticket = core_.admission().tryAdmit(2 * size + 256);
    if (!ticket) {
      core_.refusedFull++;
      this->Finish(grpc::Status(grpc::StatusCode::RESOURCE_EXHAUSTED,
                                where + "the server's queue is full (--max-queue-bytes " +
                                    std::to_string(core_.admission().maxBytes()) + "): retry later"));
      return;
    }
    ticket_ = std::move(*ticket);
    core_.inFlight++;
    core_.pool().submit(Task{[this, where] { runOne(where); },
                             [this, where] {
                               done(grpc::Status(grpc::StatusCode::UNAVAILABLE,
                                                 where + "the server is shutting down (--drain-timeout "
                                                         "passed before the request ran)"));
                             }});
  }

  void OnWriteDone(bool ok) override {
    if (!ok) {
      this->Finish(grpc::Status(grpc::StatusCode::CANCELLED, "the client went away"));
      return;
    }
    ++index_;
    response_.Clear();
    request_.Clear();
    this->StartRead(&request_);
  }

  void OnDone() override { delete this; }

 private:
  void runOne(const std::string& where) {
    if (ctx_->IsCancelled()) {
      done(grpc::Status::CANCELLED);
      return;
    }
    if (std::chrono::system_clock::now() > ctx_->deadline()) {
      core_.expiredInQueue++;
      done(grpc::Status(grpc::StatusCode::DEADLINE_EXCEEDED, where + "the deadline passed; not run"));
      return;
    }
    if (core_.options().testCallDelay.count() > 0) std::this_thread::sleep_for(core_.options().testCallDelay);
    std::shared_ptr<Engine> engine = core_.engine();
    try {
      run_(*engine, request_, &response_, access_);
      core_.metrics().pointsProcessed(response_.count());
    } catch (...) {
      const grpc::Status s = statusOfCurrentException(core_, engine);
      done(grpc::Status(s.error_code(), where + s.error_message()));
      return;
    }
    ticket_.release();
    core_.inFlight--;
    core_.completed++;
    this->StartWrite(&response_);
  }

  void done(const grpc::Status& status) {
    ticket_.release();
    core_.inFlight--;
    core_.completed++;
    this->Finish(status);
  }

  ServiceCore& core_;
  grpc::CallbackServerContext* ctx_;
  RunFn<Request> run_;
  SharedAccess access_;
  Request request_;
  v1::PointsResponse response_;
  Admission::Ticket ticket_;
  std::uint64_t index_ = 0;
};

}  // namespace

grpc::ServerBidiReactor<v1::RotateRequest, v1::PointsResponse>* RotationServiceImpl::RotateStream(
    grpc::CallbackServerContext* ctx) {
  return new StreamCall<v1::RotateRequest>(core_, ctx, runRotate);
}

grpc::ServerBidiReactor<v1::TransformRequest, v1::PointsResponse>* RotationServiceImpl::TransformStream(
    grpc::CallbackServerContext* ctx) {
  return new StreamCall<v1::TransformRequest>(core_, ctx, runTransform);
}

grpc::ServerBidiReactor<v1::DeskewRequest, v1::PointsResponse>* RotationServiceImpl::DeskewStream(
    grpc::CallbackServerContext* ctx) {
  return new StreamCall<v1::DeskewRequest>(core_, ctx, runDeskew);
}

}  // namespace vkrot::service
