// The streaming RPCs under --max-pending-bytes (PendingGate, StreamReads): each chunk a stream
// reads is admitted by the same gate as the unary calls, charged twice gRPC's receive limit while
// it is read and handed on and the stream's window between chunks; a stream waiting for room has
// no read outstanding; a stream whose first read would pass the cap gets RESOURCE_EXHAUSTED
// naming the flag, one already in never does.
//  - Many concurrent streams of chunks just under --max-message-bytes, and unary calls beside
//    them: every stream and call ends OK with its points checked against the reference, or
//    RESOURCE_EXHAUSTED naming --max-pending-bytes, nothing else; the peak RSS (VmHWM) is within
//    the documented bound, whose pending term is the cap (the same load without the cap holds
//    each stream's chunk raw and parsed at once); the gate's charge is 0 at the stop.
//  - Refusal and release: a stream holding the only read slot, a stream and a TransformCloud
//    call queued behind it, then a stream, a TransformCloud call and a unary call refused naming
//    the flag; the queued TransformCloud call whose deadline passes before its first read frees
//    its place (a later stream queues and completes); the holder's
//    second chunk re-enters the full gate and is not refused; a TransformCloud call in 4 KiB
//    chunks completes through the gate with its points checked.
#include <atomic>
#include <cfloat>
#include <cmath>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "service/memory_check.hpp"
#include "service/metrics_scrape.hpp"
#include "service/pending_support.hpp"
#include "service/server_process.hpp"
#include "service/service_client.hpp"

namespace vkrot::test {
namespace {

using namespace std::chrono_literals;
namespace v1 = vkrot::v1;

// The pose of the TransformStream chunks: the identity rotation and this translation.
const glm::dvec3 kShift(3.0, -2.0, 0.5);

v1::TransformRequest shiftRequest(const std::vector<glm::vec3>& p) {
  v1::TransformRequest r;
  r.mutable_points()->set_layout(v1::POINT_LAYOUT_XYZ_F32);
  r.mutable_points()->set_data(bytesOf(p));
  auto* q = r.mutable_pose()->mutable_quaternion();
  q->set_order(v1::QUAT_ORDER_WXYZ);
  for (double c : {1.0, 0.0, 0.0, 0.0}) q->add_components(c);
  for (int i = 0; i < 3; ++i) r.mutable_pose()->add_translation(kShift[i]);
  return r;
}

// Whether `resp` holds `p` shifted by kShift (every 997th point; float32 rounding of the sum).
bool shiftedCorrectly(const std::vector<glm::vec3>& p, const v1::PointsResponse& resp) {
  if (resp.points().data().size() != p.size() * 12) return false;
  const auto out = arrayOf<glm::vec3>(resp.points().data());
  for (std::size_t i = 0; i < p.size(); i += 997) {
    const glm::dvec3 want = glm::dvec3(p[i]) + kShift;
    const glm::dvec3 d = glm::dvec3(out[i]) - want;
    if (std::sqrt(glm::dot(d, d)) > 4 * FLT_EPSILON * (std::sqrt(glm::dot(want, want)) + 10)) return false;
  }
  return true;
}

// One stream's outcome, and what the test saw in all of them.
struct Tally {
  std::atomic<int> ok{0}, refused{0}, other{0};
  std::mutex mutex;
  std::string otherExample;
  void add(const grpc::Status& s, bool correct) {
    if (s.ok() && correct) {
      ok++;
    } else if (refusedByTheCap(s)) {
      refused++;
    } else {
      other++;
      std::lock_guard lock(mutex);
      otherExample = std::to_string(s.error_code()) + " " + s.error_message() + (s.ok() ? " (wrong points)" : "");
    }
  }
};

TEST(ServicePendingStreams, ManyStreamsOfLargeChunksAndUnaryCallsStayWithinTheCap) {
  // 4 MiB messages; a cap of two messages read at once (2 x 34 MiB) and 48 windows (44 callers
  // here); a queue with room for every stream's chunk and response, so that only the cap may
  // refuse.
  const std::uint64_t cap = 2 * readCharge(4194304) + 48 * kWaitCharge;
  constexpr int kStreams = 40, kChunks = 2, kUnaryCallers = 4, kUnaryCalls = 2;
  const std::vector<std::string> flags = {"--backend", "cpu-fast", "--workers", "4",
                                          "--max-queue-bytes", std::to_string(std::uint64_t(64) << 20),
                                          "--max-message-bytes", "4194304", "--max-pending-bytes",
                                          std::to_string(cap)};
  ServerOptions so;
  so.flags = flags;
  so.tcp = false;
  ServerProcess server(so);
  ASSERT_TRUE(server.started()) << server.outcome().err;
  MemoryWatch watch(server.pid());

  const auto p = randomPoints(349000, 23);  // 4,188,000 B of points, just under the limit
  const std::vector<v1::RotateRequest> rotations = {rotateRequest(p, 0.25), rotateRequest(p, -0.5)};
  const v1::TransformRequest shift = shiftRequest(p);
  ASSERT_LT(rotations[0].ByteSizeLong(), 4194304u);
  ASSERT_LT(shift.ByteSizeLong(), 4194304u);
  Tally streams, unary;
  std::vector<std::thread> threads;
  for (int t = 0; t < kStreams; ++t) {
    threads.emplace_back([&, t] {
      auto stub = v1::RotationService::NewStub(channelTo(server.unixAddress()));
      grpc::ClientContext ctx;
      ctx.set_deadline(in(90s));
      bool correct = true;
      grpc::Status status;
      if (t % 4 == 3) {  // every fourth a TransformStream
        auto stream = stub->TransformStream(&ctx);
        for (int c = 0; c < kChunks && correct; ++c) {
          v1::PointsResponse resp;
          correct = stream->Write(shift) && stream->Read(&resp) && shiftedCorrectly(p, resp);
        }
        stream->WritesDone();
        status = stream->Finish();
      } else {
        auto stream = stub->RotateStream(&ctx);
        for (int c = 0; c < kChunks && correct; ++c) {
          v1::PointsResponse resp;
          const double angle = rotations[c % 2].axis_angle().angle();
          correct = stream->Write(rotations[c % 2]) && stream->Read(&resp) && rotatedCorrectly(p, resp, angle);
        }
        stream->WritesDone();
        status = stream->Finish();
      }
      streams.add(status, correct);
    });
  }
  for (int t = 0; t < kUnaryCallers; ++t) {
    threads.emplace_back([&] {
      auto stub = v1::RotationService::NewStub(channelTo(server.unixAddress()));
      for (int i = 0; i < kUnaryCalls; ++i) {
        grpc::ClientContext ctx;
        ctx.set_deadline(in(90s));
        v1::PointsResponse resp;
        const grpc::Status s = stub->Rotate(&ctx, rotations[0], &resp);
        unary.add(s, s.ok() && rotatedCorrectly(p, resp));
      }
    });
  }
  for (auto& t : threads) t.join();
  const std::uint64_t peak = watch.finish();
  std::printf("[ pending ] streams: %d OK, %d refused by --max-pending-bytes, %d other; unary: %d OK, %d refused, "
              "%d other; peak RSS %llu MiB\n",
              streams.ok.load(), streams.refused.load(), streams.other.load(), unary.ok.load(),
              unary.refused.load(), unary.other.load(), static_cast<unsigned long long>(peak >> 20));
  EXPECT_EQ(streams.other.load(), 0) << streams.otherExample;
  EXPECT_EQ(unary.other.load(), 0) << unary.otherExample;
  EXPECT_EQ(streams.ok + streams.refused, kStreams);
  EXPECT_EQ(unary.ok + unary.refused, kUnaryCallers * kUnaryCalls);
  EXPECT_GT(streams.ok.load(), 0);
  EXPECT_GT(unary.ok.load(), 0);
  const MemoryBound bound = MemoryBound::forFlags(flags, kStreams + kUnaryCallers, rotations[0].ByteSizeLong() + 64);
  expectPeakWithinBound(peak, bound);
  expectServingWithinBound(server, server.unixAddress(), bound);
  const Outcome& o = server.stop();
  EXPECT_TRUE(o.exited && o.code == 0) << o.describe() << "\n" << o.err;
  EXPECT_EQ(stopField(o.err, "refused_pending_full"), streams.refused + unary.refused) << o.err;
  EXPECT_EQ(stopField(o.err, "pending_bytes"), 0) << o.err;
  const long long gatePeak = stopField(o.err, "pending_peak_bytes");
  EXPECT_GE(gatePeak, static_cast<long long>(readCharge(4194304))) << o.err;
  EXPECT_LE(gatePeak, static_cast<long long>(cap)) << o.err;
}

// An XYZ file of `n` points, one "x y z" line each.
std::string xyzFile(int n) {
  std::ostringstream s;
  s.precision(9);
  for (int i = 0; i < n; ++i) s << i * 0.5 << " " << -i * 0.25 << " " << (i % 7) << "\n";
  return s.str();
}

// TransformCloud of `file` shifted by kShift (identity rotation), in `chunk`-byte messages.
grpc::Status shiftCloud(v1::RotationService::Stub& stub, const std::string& file, std::size_t chunk,
                        std::string* out, std::chrono::milliseconds deadline = 30s) {
  grpc::ClientContext ctx;
  ctx.set_deadline(in(deadline));
  auto stream = stub.TransformCloud(&ctx);
  v1::CloudChunk first;
  auto* q = first.mutable_options()->mutable_pose()->mutable_quaternion();
  q->set_order(v1::QUAT_ORDER_WXYZ);
  for (double c : {1.0, 0.0, 0.0, 0.0}) q->add_components(c);
  for (int i = 0; i < 3; ++i) first.mutable_options()->mutable_pose()->add_translation(kShift[i]);
  std::thread writer([&] {
    bool ok = stream->Write(first);
    for (std::size_t at = 0; ok && at < file.size(); at += chunk) {
      v1::CloudChunk c;
      c.set_data(file.substr(at, chunk));
      ok = stream->Write(c);
    }
    stream->WritesDone();
  });
  v1::CloudOutput o;
  while (stream->Read(&o)) *out += o.data();
  writer.join();
  return stream->Finish();
}

// Whether `out` holds xyzFile(n)'s points shifted by kShift, in order.
bool cloudShiftedCorrectly(const std::string& out, int n) {
  std::istringstream in(out);
  std::string line;
  int i = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    double x = 0, y = 0, z = 0;
    if (!(fields >> x >> y >> z) || i >= n) return false;
    const glm::dvec3 want = glm::dvec3(i * 0.5, -i * 0.25, i % 7) + kShift;
    if (std::abs(x - want.x) + std::abs(y - want.y) + std::abs(z - want.z) > 1e-4 * (1 + std::abs(want.x) + std::abs(want.y))) {
      return false;
    }
    ++i;
  }
  return i == n;
}

TEST(ServicePendingStreams, AStreamPastTheCapIsRefusedAndAQueuedOneFreesItsPlace) {
  // Room for one message being read and two calls waiting, not three.
  const std::uint64_t cap = readCharge(1048576) + 2 * kWaitCharge + kWaitCharge / 2;
  ServerOptions so;
  so.flags = {"--backend", "cpu", "--workers", "2", "--max-message-bytes", "1048576",
              "--max-pending-bytes", std::to_string(cap), "--metrics-listen", "127.0.0.1:0"};
  so.tcp = false;
  ServerProcess server(so);
  ASSERT_TRUE(server.started()) << server.outcome().err;
  const int metrics = metricsPort(server.startLine());
  ASSERT_NE(metrics, 0) << server.startLine();
  auto channel = channelTo(server.unixAddress());
  auto stub = v1::RotationService::NewStub(channel);
  const auto p = randomPoints(2000, 7);  // 24 KB chunks: a queued one fits its window
  const v1::RotateRequest req = rotateRequest(p);

  // Each client below sends its chunks and half-closes on its own, as streaming clients do: a
  // stream whose read was admitted holds the read slot until its client sends.
  struct StreamClient {
    grpc::ClientContext ctx;
    std::unique_ptr<grpc::ClientReaderWriter<v1::RotateRequest, v1::PointsResponse>> stream;
    std::atomic<bool> answered{false};
    bool correct = false;
    grpc::Status status;
    std::thread thread;
    // Opens the stream (the server enters it in the gate).
    void open(v1::RotationService::Stub& stub, std::chrono::milliseconds deadline) {
      ctx.set_deadline(in(deadline));
      stream = stub.RotateStream(&ctx);
    }
    // Sends one chunk, checks its answer, half-closes and ends, on its own thread.
    void run(const v1::RotateRequest& req, const std::vector<glm::vec3>& p) {
      thread = std::thread([this, &req, &p] {
        v1::PointsResponse resp;
        correct = stream->Write(req) && stream->Read(&resp) && rotatedCorrectly(p, resp);
        answered = true;
        stream->WritesDone();
        status = stream->Finish();
      });
    }
  };

  // The holder takes the read slot and sends nothing yet; two streams queue behind it, the
  // first with its chunk sent at once (it fits the window).
  StreamClient holder, queued, later;
  holder.open(*stub, 60s);
  std::this_thread::sleep_for(300ms);
  queued.open(*stub, 60s);
  queued.run(req, p);
  std::this_thread::sleep_for(300ms);
  // The second a TransformCloud call, queued before its first request was read.
  grpc::ClientContext expiringCtx;
  expiringCtx.set_deadline(in(1500ms));
  auto expiring = stub->TransformCloud(&expiringCtx);
  std::this_thread::sleep_for(300ms);

  // The gate is full: a new stream, a TransformCloud call and a unary call are refused at once.
  {
    grpc::ClientContext ctx;
    ctx.set_deadline(in(10s));
    auto refused = stub->RotateStream(&ctx);
    refused->Write(req);
    v1::PointsResponse resp;
    EXPECT_FALSE(refused->Read(&resp));
    const grpc::Status s = refused->Finish();
    EXPECT_TRUE(refusedByTheCap(s)) << s.error_code() << " " << s.error_message();
    EXPECT_NE(s.error_message().find("request 0: "), std::string::npos) << s.error_message();
  }
  {
    std::string out;
    const grpc::Status s = shiftCloud(*stub, xyzFile(10), 4096, &out, 10s);
    EXPECT_TRUE(refusedByTheCap(s)) << s.error_code() << " " << s.error_message();
  }
  {
    grpc::ClientContext ctx;
    ctx.set_deadline(in(10s));
    v1::PointsResponse resp;
    const grpc::Status s = stub->Rotate(&ctx, req, &resp);
    EXPECT_TRUE(refusedByTheCap(s)) << s.error_code() << " " << s.error_message();
  }
  EXPECT_FALSE(queued.answered.load()) << "a queued stream was read while the read slot was held";
  // Charged now: the holder's read and the two windows waiting.
  EXPECT_EQ(sample(scrape(metrics), "vkrot_pending_bytes"), double(readCharge(1048576) + 2 * kWaitCharge));

  // The TransformCloud call's deadline passes while it is queued: its place is freed, so a new
  // stream queues (rather than being refused) and completes later.
  const grpc::Status expired = expiring->Finish();
  EXPECT_EQ(expired.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED) << expired.error_message();
  std::this_thread::sleep_for(200ms);
  later.open(*stub, 60s);
  later.run(req, p);

  // The holder sends two chunks: the second re-enters the full gate and is not refused.
  for (double angle : {0.25, -1.0}) {
    v1::PointsResponse resp;
    const bool answered = holder.stream->Write(rotateRequest(p, angle)) && holder.stream->Read(&resp);
    EXPECT_TRUE(answered) << angle;
    if (!answered) break;
    EXPECT_TRUE(rotatedCorrectly(p, resp, angle)) << angle;
  }
  holder.stream->WritesDone();
  const grpc::Status held = holder.stream->Finish();
  EXPECT_TRUE(held.ok()) << held.error_code() << " " << held.error_message();
  for (StreamClient* c : {&queued, &later}) {
    c->thread.join();
    EXPECT_TRUE(c->correct);
    EXPECT_TRUE(c->status.ok()) << c->status.error_code() << " " << c->status.error_message();
  }

  // A TransformCloud call through the gate, one read at a time in 4 KiB chunks.
  {
    constexpr int kPoints = 3000;
    const std::string file = xyzFile(kPoints);
    std::string out;
    const grpc::Status s = shiftCloud(*stub, file, 4096, &out);
    EXPECT_TRUE(s.ok()) << s.error_code() << " " << s.error_message();
    EXPECT_TRUE(cloudShiftedCorrectly(out, kPoints)) << out.substr(0, 200);
  }

  {
    const std::string text = scrape(metrics);
    EXPECT_EQ(sample(text, "vkrot_pending_bytes"), 0) << text;
    EXPECT_GE(sample(text, "vkrot_pending_peak_bytes"), double(readCharge(1048576) + 2 * kWaitCharge)) << text;
    EXPECT_LE(sample(text, "vkrot_pending_peak_bytes"), double(cap)) << text;
  }
  const Outcome& o = server.stop();
  EXPECT_TRUE(o.exited && o.code == 0) << o.describe() << "\n" << o.err;
  EXPECT_EQ(stopField(o.err, "refused_pending_full"), 3) << o.err;
  EXPECT_EQ(stopField(o.err, "pending_bytes"), 0) << o.err;
  EXPECT_LE(stopField(o.err, "pending_peak_bytes"), static_cast<long long>(cap)) << o.err;
}

}  // namespace
}  // namespace vkrot::test
