// vkrot_batch_size against a real server (lavapipe): concurrent small Rotate calls are packed by
// the engine into batches, each observed once in the histogram, so after N such calls its
// _count is at least one and its _sum is N (every small call runs in exactly one batch).
#include <atomic>
#include <cmath>
#include <limits>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>

#include "service/metrics_scrape.hpp"
#include "service/server_process.hpp"
#include "service/service_client.hpp"

namespace vkrot::test {
namespace {

using namespace std::chrono_literals;
namespace v1 = vkrot::v1;

TEST(ServiceBatchMetrics, ConcurrentSmallCallsAreCountedInBatches) {
  ServerOptions o;
  o.flags = {"--backend", "vulkan", "--metrics-listen", "127.0.0.1:0", "--max-batch-delay-us", "200"};
  o.tcp = false;
  ServerProcess server(o);
  ASSERT_TRUE(server.started()) << server.outcome().err;
  const std::string& line = server.startLine();
  const std::size_t at = line.find("\"metrics\":\"127.0.0.1:");
  ASSERT_NE(at, std::string::npos) << line;
  const int port = std::atoi(line.c_str() + at + 21);
  EXPECT_EQ(sample(scrape(port), "vkrot_batch_size_count"), 0);

  // 16 clients x 8 calls of 64 points (small: under the engine's 128 elements on CPU devices).
  constexpr int kClients = 16, kCalls = 8;
  const auto p = randomPoints(64, 3);
  v1::RotateRequest req;
  req.mutable_points()->set_layout(v1::POINT_LAYOUT_XYZ_F32);
  req.mutable_points()->set_data(bytesOf(p));
  req.mutable_quaternion()->set_order(v1::QUAT_ORDER_XYZW);
  for (double c : {0.0, 0.0, std::sqrt(0.5), std::sqrt(0.5)}) req.mutable_quaternion()->add_components(c);
  std::atomic<int> ok{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < kClients; ++t) {
    threads.emplace_back([&] {
      auto stub = v1::RotationService::NewStub(channelTo(server.unixAddress()));
      for (int i = 0; i < kCalls; ++i) {
        grpc::ClientContext ctx;
        ctx.set_deadline(in(30s));
        v1::PointsResponse resp;
        if (stub->Rotate(&ctx, req, &resp).ok() && resp.points().data().size() == p.size() * 12) ok++;
      }
    });
  }
  for (auto& t : threads) t.join();
  ASSERT_EQ(ok.load(), kClients * kCalls);

  const std::string body = scrape(port);
  const double count = sample(body, "vkrot_batch_size_count");
  const double sum = sample(body, "vkrot_batch_size_sum");
  EXPECT_GT(count, 0) << body;
  EXPECT_LE(count, kClients * kCalls);
  EXPECT_EQ(sum, kClients * kCalls) << body;
  EXPECT_EQ(sample(body, "vkrot_engine_calls_total"), kClients * kCalls);
  std::printf("[ batches ] %d calls in %.0f batches (mean %.2f)\n", kClients * kCalls, count, sum / count);
  const Outcome& out = server.stop();
  EXPECT_TRUE(out.exited && out.code == 0) << out.describe() << "\n" << out.err;
}

}  // namespace
}  // namespace vkrot::test
