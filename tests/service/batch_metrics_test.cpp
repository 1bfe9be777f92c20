// vkrot_batch_size against a real server (lavapipe): concurrent small Rotate calls are packed by
// the engine into batches, each observed once in the histogram, so after N such calls its
// _count is at least one and its _sum is N (every small call runs in exactly one batch).
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <limits>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>

#include "service/server_process.hpp"
#include "service/service_client.hpp"

namespace vkrot::test {
namespace {

using namespace std::chrono_literals;
namespace v1 = vkrot::v1;

// GET /metrics on 127.0.0.1:`port`: the body (with the HTTP header in front).
std::string scrape(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    ::close(fd);
    return "";
  }
  const std::string get = "GET /metrics HTTP/1.0\r\nHost: localhost\r\n\r\n";
  std::string body;
  if (::write(fd, get.data(), get.size()) == static_cast<ssize_t>(get.size())) {
    timeval tv{5, 0};
    ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    char buffer[4096];
    for (ssize_t k; (k = ::read(fd, buffer, sizeof buffer)) > 0;) body.append(buffer, std::size_t(k));
  }
  ::close(fd);
  return body;
}

// The value of the sample `name` (no labels), NaN when absent.
double sample(const std::string& text, const std::string& name) {
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(name + " ", 0) == 0) return std::stod(line.substr(name.size() + 1));
  }
  return std::numeric_limits<double>::quiet_NaN();
}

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
