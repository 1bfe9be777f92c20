// Streams cancelled at random moments under --max-pending-bytes (PendingGate, StreamReads):
// while waiting for the gate, while a chunk is read, run or written. With one read slot and
// room for 16 windows, 24 streams of 1 MB chunks, a third of them cancelled by the client after
// a random delay: every stream ends OK with its points checked, CANCELLED (only a cancelled
// one), or RESOURCE_EXHAUSTED naming --max-pending-bytes, nothing else; afterwards a new stream
// completes (no read slot or window left charged), the server is serving within its memory
// bound and its stop line reports no charge left.
#include <atomic>
#include <mutex>
#include <random>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "service/memory_check.hpp"
#include "service/pending_support.hpp"
#include "service/server_process.hpp"
#include "service/service_client.hpp"

namespace vkrot::test {
namespace {

using namespace std::chrono_literals;
namespace v1 = vkrot::v1;

TEST(ServicePendingStreams, StreamsCancelledAtRandomLeaveNoChargeBehind) {
  const std::uint64_t cap = readCharge(1048576) + 16 * kWaitCharge;
  const std::vector<std::string> flags = {"--backend", "cpu", "--workers", "2", "--max-message-bytes", "1048576",
                                          "--max-pending-bytes", std::to_string(cap)};
  ServerOptions so;
  so.flags = flags;
  so.tcp = false;
  ServerProcess server(so);
  ASSERT_TRUE(server.started()) << server.outcome().err;
  MemoryWatch watch(server.pid());

  constexpr int kStreams = 24, kChunks = 4;
  const auto p = randomPoints(80000, 31);  // 960,000 B of points, under the limit
  const v1::RotateRequest req = rotateRequest(p);
  ASSERT_LT(req.ByteSizeLong(), 1048576u);
  std::atomic<int> ok{0}, cancelled{0}, refused{0}, other{0};
  std::mutex otherMutex;
  std::string otherExample;
  std::vector<std::thread> threads;
  for (int t = 0; t < kStreams; ++t) {
    threads.emplace_back([&, t] {
      auto stub = v1::RotationService::NewStub(channelTo(server.unixAddress()));
      grpc::ClientContext ctx;
      ctx.set_deadline(in(60s));
      const bool cancels = t % 3 == 0;
      std::thread canceller;
      if (cancels) {
        std::mt19937 rng(static_cast<unsigned>(t));
        const auto delay = std::chrono::milliseconds(rng() % 600);
        canceller = std::thread([&ctx, delay] {
          std::this_thread::sleep_for(delay);
          ctx.TryCancel();
        });
      }
      auto stream = stub->RotateStream(&ctx);
      bool correct = true;
      for (int c = 0; c < kChunks && correct; ++c) {
        v1::PointsResponse resp;
        correct = stream->Write(req) && stream->Read(&resp) && rotatedCorrectly(p, resp);
      }
      stream->WritesDone();
      const grpc::Status s = stream->Finish();
      if (canceller.joinable()) canceller.join();
      if (s.ok() && correct) {
        ok++;
      } else if (cancels && s.error_code() == grpc::StatusCode::CANCELLED) {
        cancelled++;
      } else if (refusedByTheCap(s)) {
        refused++;
      } else {
        other++;
        std::lock_guard lock(otherMutex);
        otherExample = std::to_string(s.error_code()) + " " + s.error_message() + (s.ok() ? " (wrong points)" : "");
      }
    });
  }
  for (auto& t : threads) t.join();
  std::printf("[ pending ] %d OK, %d cancelled, %d refused by --max-pending-bytes, %d other\n", ok.load(),
              cancelled.load(), refused.load(), other.load());
  EXPECT_EQ(other.load(), 0) << otherExample;
  EXPECT_EQ(ok + cancelled + refused, kStreams);
  EXPECT_GT(ok.load(), 0);

  // Nothing left charged: a new stream reads and completes at once.
  {
    auto stub = v1::RotationService::NewStub(channelTo(server.unixAddress()));
    grpc::ClientContext ctx;
    ctx.set_deadline(in(10s));
    auto stream = stub->RotateStream(&ctx);
    v1::PointsResponse resp;
    EXPECT_TRUE(stream->Write(req) && stream->Read(&resp) && rotatedCorrectly(p, resp));
    stream->WritesDone();
    const grpc::Status s = stream->Finish();
    EXPECT_TRUE(s.ok()) << s.error_code() << " " << s.error_message();
  }
  const std::uint64_t peak = watch.finish();
  const MemoryBound bound = MemoryBound::forFlags(flags, kStreams, req.ByteSizeLong() + 64);
  expectPeakWithinBound(peak, bound);
  expectServingWithinBound(server, server.unixAddress(), bound);
  const Outcome& o = server.stop();
  EXPECT_TRUE(o.exited && o.code == 0) << o.describe() << "\n" << o.err;
  // A stream the client cancelled may have been refused first (the client sees CANCELLED).
  const long long refusedByServer = stopField(o.err, "refused_pending_full");
  EXPECT_GE(refusedByServer, refused.load()) << o.err;
  EXPECT_LE(refusedByServer, refused.load() + cancelled.load()) << o.err;
  EXPECT_EQ(stopField(o.err, "pending_bytes"), 0) << o.err;
  EXPECT_LE(stopField(o.err, "pending_peak_bytes"), static_cast<long long>(cap)) << o.err;
}

}  // namespace
}  // namespace vkrot::test
