// TransformCloud: a PLY or XYZ file streamed in, the transformed file streamed out, by
// vkrot_pointcloud's job (the CLI's `vkrot rotate` semantics) reading one pipe and writing
// another. A feeder thread writes each request's bytes into the input pipe before the next
// request is read, and a pump thread sends the output pipe's bytes in messages of at most
// 64 KiB, one write in flight: memory stays at the pipes' buffers and the job's few chunks
// whatever the file's size. Bad input ends the call with INVALID_ARGUMENT naming the client's
// file (CloudOptions.input_name) and the line or byte offset (the output already sent is to be
// discarded). Under --max-pending-bytes each request is read once the PendingGate gives room
// (StreamReads), and its read charge is held until the feeder has written its bytes.
#include <fcntl.h>
#include <unistd.h>

#include <condition_variable>
#include <mutex>
#include <thread>

#include "decode.hpp"
#include "pointcloud/job.hpp"
#include "rotation_service.hpp"

namespace vkrot::service {
namespace {

constexpr std::size_t kOutputChunk = 64 * 1024;

std::string replaceAll(std::string text, const std::string& from, const std::string& to) {
  for (std::size_t at = 0; (at = text.find(from, at)) != std::string::npos; at += to.size()) {
    text.replace(at, from.size(), to);
  }
  return text;
}

// The client's name for its input (CloudOptions.input_name) as it may appear in a message:
// control characters (newlines included) and DEL become '?', and past kMaxInputName bytes it
// is cut (at a UTF-8 character boundary) and ends in "...". Empty: "<input stream>".
constexpr std::size_t kMaxInputName = 256;
std::string sanitisedInputName(const std::string& name) {
  if (name.empty()) return "<input stream>";
  std::string out;
  std::size_t end = name.size();
  if (end > kMaxInputName) {
    end = kMaxInputName;
    while (end > 0 && (static_cast<unsigned char>(name[end]) & 0xC0) == 0x80) --end;
  }
  out.reserve(end + 3);
  for (std::size_t i = 0; i < end; ++i) {
    const unsigned char c = static_cast<unsigned char>(name[i]);
    out += c < 0x20 || c == 0x7F ? '?' : name[i];
  }
  if (end < name.size()) out += "...";
  return out;
}

bool writeAll(int fd, const char* data, std::size_t n) {
  while (n > 0) {
    const ssize_t k = ::write(fd, data, n);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) return false;
    data += k;
    n -= static_cast<std::size_t>(k);
  }
  return true;
}

struct CloudState {
  explicit CloudState(PendingGate* gate) : reads(gate, this) {}
  std::mutex mutex;
  std::condition_variable wake;
  grpc::ServerBidiReactor<v1::CloudChunk, v1::CloudOutput>* reactor = nullptr;
  bool finished = false;     // Finish called: the reactor is not to be touched
  bool cancelled = false;
  bool chunkReady = false;   // request holds bytes for the feeder
  bool inputDone = false;    // the client half-closed
  bool writeDone = true;     // no write in flight
  bool writeFailed = false;
  v1::CloudChunk request;
  v1::CloudOutput output;
  int inWrite = -1, inRead = -1, outWrite = -1, outRead = -1;
  std::uint64_t bytesIn = 0, bytesOut = 0;

  bool jobStarted = false;   // the job's threads run (they end the call)
  StreamReads reads;         // its reads through the PendingGate (not under `mutex`)

  void finish(const grpc::Status& status) {
    std::lock_guard lock(mutex);
    if (finished) return;
    finished = true;
    reactor->Finish(status);
  }
  // Reads the next request, now or once the gate gives room (`mutex` not held). False if the
  // call is being ended instead.
  bool readNext(ServiceCore& core) {
    switch (reads.next([this] { startRead(); })) {
      case StreamReads::Next::Read: startRead(); return true;
      case StreamReads::Next::Waiting: return true;
      case StreamReads::Next::Refused:
        core.refusedPending++;
        finish(grpc::Status(grpc::StatusCode::RESOURCE_EXHAUSTED, core.pendingGate->refusalMessage()));
        return false;
      case StreamReads::Next::Stopped: return false;
    }
    return false;
  }
  void startRead() {
    std::lock_guard lock(mutex);
    if (!finished) reactor->StartRead(&request);
  }
};

class CloudCall final : public grpc::ServerBidiReactor<v1::CloudChunk, v1::CloudOutput> {
 public:
  CloudCall(ServiceCore& core, grpc::CallbackServerContext* ctx)
      : core_(core), state_(std::make_shared<CloudState>(core.pendingGate)) {
    state_->reactor = this;
    if (core_.refuseForDrain(ctx)) {
      core_.refusedDraining++;
      state_->finish(grpc::Status(grpc::StatusCode::UNAVAILABLE, "the server is shutting down"));
      return;
    }
    state_->readNext(core_);
  }

  void OnReadDone(bool ok) override {
    std::shared_ptr<CloudState> s = state_;
    if (!started_) {
      started_ = true;
      if (!ok) {
        s->finish(grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "options: no request message"));
        return;
      }
      try {
        start(s->request.options());
      } catch (const Error& e) {
        s->finish(grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, e.what()));
        return;
      }
    }
    if (!ok) s->reads.close();  // the input ended: nothing more is read
    std::lock_guard lock(s->mutex);
    if (!ok) s->inputDone = true;
    else s->chunkReady = true;
    s->wake.notify_all();
  }

  void OnWriteDone(bool ok) override {
    std::lock_guard lock(state_->mutex);
    state_->writeDone = true;
    if (!ok) state_->writeFailed = true;
    state_->wake.notify_all();
  }

  void OnCancel() override {
    const bool waiting = state_->reads.cancel();
    bool jobStarted = false;
    {
      std::lock_guard lock(state_->mutex);
      state_->cancelled = true;
      jobStarted = state_->jobStarted;
      state_->wake.notify_all();
    }
    // Waiting for the gate before its first request: no job ends the call.
    if (waiting && !jobStarted) state_->finish(grpc::Status(grpc::StatusCode::CANCELLED, "the call was cancelled"));
  }

  void OnDone() override {
    state_->reads.close();
    delete this;
  }

 private:
  void start(const v1::CloudOptions& options) {
    pointcloud::JobOptions job;
    const std::string& in = options.input_format();
    if (!in.empty() && in != "ply" && in != "xyz") {
      throw Error(Error::Kind::InvalidArgument, "options.input_format: \"" + in + "\" is not ply or xyz");
    }
    const std::string& out = options.output_format();
    if (out.empty()) job.format = pointcloud::OutputFormat::Same;
    else if (out == "ply-binary") job.format = pointcloud::OutputFormat::PlyBinaryLittleEndian;
    else if (out == "ply-ascii") job.format = pointcloud::OutputFormat::PlyAscii;
    else if (out == "xyz") job.format = pointcloud::OutputFormat::Xyz;
    else throw Error(Error::Kind::InvalidArgument, "options.output_format: \"" + out + "\" is not ply-binary, ply-ascii or xyz");
    if (!options.has_pose()) throw Error(Error::Kind::InvalidArgument, "options.pose: not set");
    const Pose pose = decodePose(options.pose(), "options.pose");
    pointcloud::RigidSpec rigid;
    rigid.rotation = pose.rotation;
    if (options.pose().has_axis_angle()) {
      // The Rodrigues kernel, as `vkrot rotate --axis-angle-*` runs locally (checked by decodePose).
      const v1::AxisAngle& aa = options.pose().axis_angle();
      rigid.rotation = pointcloud::AxisAngle{glm::dvec3(aa.axis(0), aa.axis(1), aa.axis(2)), aa.angle()};
    }
    rigid.translation = pose.translation;
    if (options.center_size() != 0) rigid.center = decodeVector3(options.center(), "options.center");
    job.transform = rigid;

    int inPipe[2], outPipe[2];
    if (::pipe2(inPipe, O_CLOEXEC) != 0) throw Error(Error::Kind::Io, "pipe failed");
    if (::pipe2(outPipe, O_CLOEXEC) != 0) {
      ::close(inPipe[0]);
      ::close(inPipe[1]);
      throw Error(Error::Kind::Io, "pipe failed");
    }
    std::shared_ptr<CloudState> s = state_;
    s->inRead = inPipe[0], s->inWrite = inPipe[1], s->outRead = outPipe[0], s->outWrite = outPipe[1];
    const std::string inName = "/proc/self/fd/" + std::to_string(s->inRead);
    const std::string outName = "/proc/self/fd/" + std::to_string(s->outWrite);
    job.input = inName;
    job.output = outName;
    std::shared_ptr<Engine> engine = core_.engine();
    ServiceCore* core = &core_;
    core_.inFlight++;
    {
      std::lock_guard lock(s->mutex);
      s->jobStarted = true;
    }
    // The job and the output pump.
    const std::string clientName = sanitisedInputName(options.input_name());
    std::thread([s, job, engine, core, inName, outName, clientName] {
      grpc::Status status;
      pointcloud::JobStats stats;
      std::thread pump([s] {
        char buffer[kOutputChunk];
        for (;;) {
          const ssize_t k = ::read(s->outRead, buffer, sizeof buffer);
          if (k < 0 && errno == EINTR) continue;
          if (k <= 0) break;
          std::unique_lock lock(s->mutex);
          s->wake.wait(lock, [&] { return s->writeDone || s->cancelled; });
          if (s->cancelled || s->writeFailed || s->finished) continue;  // drain the pipe
          s->output.Clear();
          s->output.set_data(buffer, static_cast<std::size_t>(k));
          s->bytesOut += static_cast<std::uint64_t>(k);
          s->writeDone = false;
          s->reactor->StartWrite(&s->output);
        }
      });
      try {
        stats = pointcloud::run(*engine, job);
      } catch (const Error& e) {
        const std::string message = replaceAll(replaceAll(e.what(), inName, clientName), outName, "<output stream>");
        status = grpc::Status(e.kind() == Error::Kind::Input || e.kind() == Error::Kind::InvalidArgument
                                  ? grpc::StatusCode::INVALID_ARGUMENT
                                  : grpc::StatusCode::INTERNAL,
                              message);
      } catch (const std::exception& e) {
        status = grpc::Status(grpc::StatusCode::INTERNAL, e.what());
      }
      ::close(s->outWrite);
      pump.join();
      {
        // Unblock and end the feeder.
        std::lock_guard lock(s->mutex);
        s->inputDone = true;
        s->wake.notify_all();
      }
      std::unique_lock lock(s->mutex);
      s->wake.wait(lock, [&] { return s->writeDone || s->cancelled; });
      if (status.ok() && !s->cancelled && !s->writeFailed && !s->finished) {
        s->output.Clear();
        s->output.mutable_summary()->set_points(stats.points);
        s->output.mutable_summary()->set_bytes_in(s->bytesIn);
        s->output.mutable_summary()->set_bytes_out(s->bytesOut);
        s->writeDone = false;
        s->reactor->StartWrite(&s->output);
        s->wake.wait(lock, [&] { return s->writeDone || s->cancelled; });
      }
      if (s->cancelled) status = grpc::Status::CANCELLED;
      lock.unlock();
      ::close(s->outRead);
      ::close(s->inRead);
      core->inFlight--;
      core->completed++;
      s->finish(status);
    }).detach();
    // The feeder: each request's bytes into the job's input, then the next request.
    std::thread([s, core] {
      std::unique_lock lock(s->mutex);
      for (;;) {
        s->wake.wait(lock, [&] { return s->chunkReady || s->inputDone || s->cancelled; });
        if (s->cancelled || (!s->chunkReady && s->inputDone)) break;
        std::string data = std::move(*s->request.mutable_data());
        s->request = v1::CloudChunk();  // no buffers kept while the next one waits
        s->chunkReady = false;
        s->bytesIn += data.size();
        lock.unlock();
        const bool ok = writeAll(s->inWrite, data.data(), data.size());
        data = std::string();
        s->reads.handedOn();
        if (!ok) {
          lock.lock();
          break;
        }
        lock.lock();
        if (s->finished) break;
        lock.unlock();
        const bool reading = s->readNext(*core);
        lock.lock();
        if (!reading) break;
      }
      lock.unlock();
      ::close(s->inWrite);
    }).detach();
  }

  ServiceCore& core_;
  std::shared_ptr<CloudState> state_;
  bool started_ = false;
};

}  // namespace

grpc::ServerBidiReactor<v1::CloudChunk, v1::CloudOutput>* RotationServiceImpl::TransformCloud(
    grpc::CallbackServerContext* ctx) {
  return new CloudCall(core_, ctx);
}

}  // namespace vkrot::service
