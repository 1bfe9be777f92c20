// Messages not yet admitted under --max-pending-bytes (gRPC's memory quota): many concurrent
// callers, each on its own connection, sending unary messages just under --max-message-bytes
// at once. gRPC reads and assembles every message before the service's admission budget sees
// it. Each call must end OK (checked against the expected point count), RESOURCE_EXHAUSTED (the
// queue full, or gRPC's quota cancelling a stream: "Buffers full"), or UNAVAILABLE (gRPC 1.51
// closes connections under quota pressure: a call racing that gets "GOAWAY received", or
// "Broken pipe" when its connection closed mid-send; it may be retried): never anything else. The server stays up and its peak RSS within
// MemoryBound for its flags and callers (the quota is soft in gRPC 1.51: it lowers the usual
// peak, not the bound; see server.cpp).
#include <atomic>
#include <mutex>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "service/memory_check.hpp"
#include "service/server_process.hpp"
#include "service/service_client.hpp"

namespace vkrot::test {
namespace {

using namespace std::chrono_literals;
namespace v1 = vkrot::v1;

TEST(ServicePendingMemory, ManyConcurrentLargeMessagesStayWithinTheQuota) {
  // 4 MiB messages, room for two admitted calls (2 x 2 x 4 MB), a 16 MiB quota, 32 callers.
  const std::vector<std::string> flags = {"--backend", "cpu-fast", "--workers", "4",
                                          "--max-queue-bytes", "16777216", "--max-message-bytes",
                                          "4194304", "--max-pending-bytes", "16777216"};
  ServerOptions so;
  so.flags = flags;
  so.tcp = false;
  ServerProcess server(so);
  ASSERT_TRUE(server.started()) << server.outcome().err;
  MemoryWatch watch(server.pid());

  constexpr int kCallers = 32, kCalls = 3;
  const auto p = randomPoints(349000, 11);  // 4,188,000 B of points, just under the limit
  v1::RotateRequest req;
  req.mutable_points()->set_layout(v1::POINT_LAYOUT_XYZ_F32);
  req.mutable_points()->set_data(bytesOf(p));
  for (double a : {0.0, 1.0, 0.0}) req.mutable_axis_angle()->add_axis(a);
  req.mutable_axis_angle()->set_angle(0.25);
  ASSERT_LT(req.ByteSizeLong(), 4194304u);
  std::atomic<int> ok{0}, exhausted{0}, closed{0}, other{0};
  std::mutex otherMutex;
  std::string otherExample;
  std::vector<std::thread> threads;
  for (int t = 0; t < kCallers; ++t) {
    threads.emplace_back([&] {
      auto stub = v1::RotationService::NewStub(channelTo(server.unixAddress()));
      for (int i = 0; i < kCalls; ++i) {
        grpc::ClientContext ctx;
        ctx.set_deadline(in(60s));
        v1::PointsResponse resp;
        const grpc::Status s = stub->Rotate(&ctx, req, &resp);
        if (s.ok() && resp.points().data().size() == p.size() * 12) {
          ok++;
        } else if (s.error_code() == grpc::StatusCode::RESOURCE_EXHAUSTED) {
          exhausted++;
        } else if (s.error_code() == grpc::StatusCode::UNAVAILABLE) {
          // The quota closed the connection: "GOAWAY received" on an idle one, or a write on
          // one it closed mid-call ("Broken pipe", seen under ASan). Retryable, never lost.
          closed++;
        } else {
          other++;
          std::lock_guard lock(otherMutex);
          otherExample = std::to_string(s.error_code()) + " " + s.error_message();
        }
      }
    });
  }
  for (auto& t : threads) t.join();
  const std::uint64_t peak = watch.finish();
  std::printf("[ pending ] %d OK, %d RESOURCE_EXHAUSTED, %d UNAVAILABLE (connection closed), %d other; peak RSS %llu MiB\n",
              ok.load(), exhausted.load(), closed.load(), other.load(),
              static_cast<unsigned long long>(peak >> 20));
  EXPECT_EQ(other.load(), 0) << otherExample;
  EXPECT_EQ(ok + exhausted + closed + other, kCallers * kCalls);
  EXPECT_GT(ok.load(), 0);
  EXPECT_GT(ok + exhausted, closed);
  const MemoryBound bound = MemoryBound::forFlags(flags, kCallers, req.ByteSizeLong() + 64);
  expectPeakWithinBound(peak, bound);
  expectServingWithinBound(server, server.unixAddress(), bound);
  const Outcome& o = server.stop();
  EXPECT_TRUE(o.exited && o.code == 0) << o.describe() << "\n" << o.err;
}

}  // namespace
}  // namespace vkrot::test
