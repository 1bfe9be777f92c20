// The streaming RPCs (RotateStream, TransformStream, DeskewStream): response i answers request
// i. One request at a time per stream is read, admitted (its place in --max-queue-bytes), run
// on the worker pool and written back before the next is read, so a stream holds at most one
// request and one response whatever its length. A bad request ends the stream with its status,
// the message prefixed with the request's index. Under --max-pending-bytes each read waits for
// the PendingGate (StreamReads) without a read outstanding, and a request's read charge is given
// back once it is admitted; the request and response are freed once the response is written.
#include <chrono>
#include <thread>

#include "ops.hpp"
#include "rotation_service.hpp"

namespace vkrot::service {
namespace {

template <class Request>
using RunFn = void (*)(Engine&, Request&, v1::PointsResponse*, const SharedAccess&);

template <class Request>
class StreamCall final : public grpc::ServerBidiReactor<Request, v1::PointsResponse> {
 public:
  StreamCall(ServiceCore& core, grpc::CallbackServerContext* ctx, RunFn<Request> run)
      : core_(core), ctx_(ctx), run_(run), access_(core.accessOf(ctx->peer())), reads_(core.pendingGate, this) {
    if (core_.refuseForDrain(ctx)) {
      core_.refusedDraining++;
      this->Finish(grpc::Status(grpc::StatusCode::UNAVAILABLE, "the server is shutting down"));
      return;
    }
    readNext();
  }

  void OnReadDone(bool ok) override {
    if (!ok) {  // the client half-closed: every request was answered
      reads_.close();
      this->Finish(grpc::Status::OK);
      return;
    }
    const std::string where = "request " + std::to_string(index_) + ": ";
    if (core_.drainExpired) {
      end(grpc::Status(grpc::StatusCode::UNAVAILABLE, where + "the server is shutting down (--drain-timeout passed)"));
      return;
    }
    if (core_.recovering()) {
      end(grpc::Status(grpc::StatusCode::UNAVAILABLE, where + "the device was lost and the engine is being recreated; retry"));
      return;
    }
    const std::uint64_t size = request_.ByteSizeLong();
    if (size > core_.options().maxMessageBytes) {
      end(grpc::Status(grpc::StatusCode::RESOURCE_EXHAUSTED,
                       where + std::to_string(size) + " bytes, more than --max-message-bytes (" +
                           std::to_string(core_.options().maxMessageBytes) + "): send smaller chunks"));
      return;
    }
    std::optional<Admission::Ticket> ticket = core_.admission().tryAdmit(2 * size + 256);
    if (!ticket) {
      core_.refusedFull++;
      end(grpc::Status(grpc::StatusCode::RESOURCE_EXHAUSTED,
                       where + "the server's queue is full (--max-queue-bytes " +
                           std::to_string(core_.admission().maxBytes()) + "): retry later"));
      return;
    }
    ticket_ = std::move(*ticket);
    reads_.handedOn();  // the request is charged to the queue now
    core_.inFlight++;
    core_.pool().submit(Task{[this, where] { runOne(where); },
                             [this, where] {
                               done(grpc::Status(grpc::StatusCode::UNAVAILABLE,
                                                 where + "the server is shutting down (--drain-timeout "
                                                         "passed before the request ran)"));
                             }});
  }

  void OnWriteDone(bool ok) override {
    ticket_.release();
    if (!ok) {
      this->Finish(grpc::Status(grpc::StatusCode::CANCELLED, "the client went away"));
      return;
    }
    ++index_;
    // Assigned afresh, not cleared: Clear() keeps a chunk's buffers for the stream's life.
    response_ = v1::PointsResponse();
    request_ = Request();
    readNext();
  }

  // A stream waiting for the gate (no read outstanding) ends now; otherwise its read or its
  // request's run ends it.
  void OnCancel() override {
    if (reads_.cancel()) this->Finish(grpc::Status(grpc::StatusCode::CANCELLED, "the call was cancelled"));
  }

  void OnDone() override {
    reads_.close();
    delete this;
  }

 private:
  // Reads the next request: at once, or once the PendingGate gives room.
  void readNext() {
    switch (reads_.next([this] { this->StartRead(&request_); })) {
      case StreamReads::Next::Read: this->StartRead(&request_); return;
      case StreamReads::Next::Waiting: return;
      case StreamReads::Next::Refused:
        core_.refusedPending++;
        this->Finish(grpc::Status(grpc::StatusCode::RESOURCE_EXHAUSTED,
                                  "request " + std::to_string(index_) + ": " + core_.pendingGate->refusalMessage()));
        return;
      case StreamReads::Next::Stopped: this->Finish(grpc::Status(grpc::StatusCode::CANCELLED, "the call was cancelled")); return;
    }
  }

  // A request refused before it was admitted: it is freed and its charge given back first.
  void end(const grpc::Status& status) {
    request_ = Request();
    reads_.close();
    this->Finish(status);
  }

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
      request_ = Request();
      core_.metrics().pointsProcessed(response_.count());
    } catch (...) {
      const grpc::Status s = statusOfCurrentException(core_, engine);
      done(grpc::Status(s.error_code(), where + s.error_message()));
      return;
    }
    // The ticket stays until the response is written: it counts the response's bytes (the
    // request's are freed), and its serialised copy in gRPC's send buffer.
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
  StreamReads reads_;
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
