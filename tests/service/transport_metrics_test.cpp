// vkrot_service_transport's metrics: scraped over HTTP with a plain socket GET, every metric the
// service documents, counters moving between scrapes, the engine's counters read at each scrape.
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>
#include <string>

#include "service/listen_address.hpp"
#include "service/metrics.hpp"
#include "transport_test_support.hpp"

namespace {

using vkrot::service::ListenAddress;
using vkrot::service::Metrics;
using vkrot::service::parseListenAddress;
using vkrot::service::test::errorOf;
using Clock = std::chrono::steady_clock;

// GET `path` from host:port over a plain TCP socket; the whole response, headers and body (read
// up to its Content-Length, or to the end of the connection).
std::string httpGet(const std::string& hostPort, const std::string& path) {
  const ListenAddress address = parseListenAddress(hostPort);
  const int fd = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_in sa{};
  sa.sin_family = AF_INET;
  sa.sin_port = htons(static_cast<std::uint16_t>(address.port));
  sa.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (connect(fd, reinterpret_cast<const sockaddr*>(&sa), sizeof(sa)) != 0) {
    close(fd);
    return "connect failed: " + std::string(std::strerror(errno));
  }
  const std::string request = "GET " + path + " HTTP/1.1\r\nHost: " + hostPort + "\r\nConnection: close\r\n\r\n";
  if (write(fd, request.data(), request.size()) != static_cast<ssize_t>(request.size())) {
    close(fd);
    return "write failed";
  }
  std::string response;
  char buffer[4096];
  const auto deadline = Clock::now() + std::chrono::seconds(10);
  for (;;) {
    pollfd p{fd, POLLIN, 0};
    if (poll(&p, 1, 1000) == 0) {
      if (Clock::now() > deadline) break;
      continue;
    }
    const ssize_t n = read(fd, buffer, sizeof(buffer));
    if (n <= 0) break;
    response.append(buffer, static_cast<std::size_t>(n));
    const auto headersEnd = response.find("\r\n\r\n");
    const auto length = response.find("Content-Length: ");
    if (headersEnd != std::string::npos && length != std::string::npos && length < headersEnd &&
        response.size() >= headersEnd + 4 + std::stoul(response.substr(length + 16))) {
      break;
    }
  }
  close(fd);
  return response;
}

// The value of the sample `name` whose labels include every one of `labels` (each as
// key="value"), or NaN when there is none.
double sample(const std::string& text, const std::string& name,
              std::initializer_list<std::string> labels = {}) {
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    const auto nameEnd = line.find_first_of("{ ");
    if (line.compare(0, nameEnd, name) != 0 || nameEnd != name.size()) continue;
    bool all = true;
    for (const std::string& label : labels) all = all && line.find(label) != std::string::npos;
    if (!all) continue;
    return std::stod(line.substr(line.rfind(' ') + 1));
  }
  return std::numeric_limits<double>::quiet_NaN();
}

TEST(Metrics, ScrapedOverHttpWithCountersMoving) {
  Metrics metrics("127.0.0.1:0");
  const std::string bound = metrics.boundAddress();
  ASSERT_TRUE(bound.starts_with("127.0.0.1:")) << bound;
  EXPECT_GT(parseListenAddress(bound).port, 0);

  vkrot::EngineStats stats;
  stats.submits = 7;
  stats.calls = 40;
  stats.queueWaits = 3;
  stats.stagingBytes = 65536;
  metrics.setEngineStats([&stats] { return stats; });

  metrics.requestFinished("Rotate", 0, 0.0001, 0.002);
  metrics.requestFinished("Rotate", 0, 0.0002, 0.003);
  metrics.requestFinished("Rotate", 8, 0.0, 0.0);
  metrics.requestFinished("Deskew", 14, 0.5, 0.0);
  metrics.requestFinished("Deskew", 8, -1, -1);  // refused before it queued: not observed
  metrics.pointsProcessed(262144);
  metrics.pointsProcessed(64);
  metrics.batchSize(3);
  metrics.batchSize(64);
  metrics.queueDepth(5, 1234567);
  metrics.pendingBytes(131072, 35782656);

  std::string response = httpGet(bound, "/metrics");
  ASSERT_TRUE(response.starts_with("HTTP/1.1 200") || response.starts_with("HTTP/1.0 200"))
      << response.substr(0, 200);
  const std::string body = response.substr(response.find("\r\n\r\n") + 4);
  EXPECT_EQ(sample(body, "vkrot_requests_total", {"method=\"Rotate\"", "code=\"OK\""}), 2);
  EXPECT_EQ(sample(body, "vkrot_requests_total",
                   {"method=\"Rotate\"", "code=\"RESOURCE_EXHAUSTED\""}),
            1);
  EXPECT_EQ(sample(body, "vkrot_requests_total", {"method=\"Deskew\"", "code=\"UNAVAILABLE\""}),
            1);
  EXPECT_EQ(sample(body, "vkrot_requests_total",
                   {"method=\"Deskew\"", "code=\"RESOURCE_EXHAUSTED\""}),
            1);
  EXPECT_EQ(sample(body, "vkrot_request_duration_seconds_count", {"stage=\"queue\""}), 4);
  EXPECT_EQ(sample(body, "vkrot_request_duration_seconds_count", {"stage=\"compute\""}), 4);
  EXPECT_NEAR(sample(body, "vkrot_request_duration_seconds_sum", {"stage=\"compute\""}), 0.005,
              1e-12);
  EXPECT_EQ(sample(body, "vkrot_request_duration_seconds_bucket",
                   {"stage=\"queue\"", "le=\"+Inf\""}),
            4);
  EXPECT_EQ(sample(body, "vkrot_points_processed_total"), 262208);
  EXPECT_EQ(sample(body, "vkrot_batch_size_count"), 2);
  EXPECT_EQ(sample(body, "vkrot_batch_size_bucket", {"le=\"4\""}), 1);
  EXPECT_EQ(sample(body, "vkrot_batch_size_bucket", {"le=\"64\""}), 2);
  EXPECT_EQ(sample(body, "vkrot_queue_depth_requests"), 5);
  EXPECT_EQ(sample(body, "vkrot_queue_depth_bytes"), 1234567);
  EXPECT_EQ(sample(body, "vkrot_pending_bytes"), 131072);
  EXPECT_EQ(sample(body, "vkrot_pending_peak_bytes"), 35782656);
  EXPECT_EQ(sample(body, "vkrot_device_submits_total"), 7);
  EXPECT_EQ(sample(body, "vkrot_engine_calls_total"), 40);
  EXPECT_EQ(sample(body, "vkrot_engine_queue_waits_total"), 3);
  EXPECT_EQ(sample(body, "vkrot_staging_bytes"), 65536);
  EXPECT_NE(body.find("# TYPE vkrot_requests_total counter"), std::string::npos);
  EXPECT_NE(body.find("# TYPE vkrot_request_duration_seconds histogram"), std::string::npos);

  // They move: the engine's counters are read at each scrape.
  stats.submits = 9;
  metrics.requestFinished("Rotate", 0, 0, 0);
  metrics.queueDepth(0, 0);
  response = httpGet(bound, "/metrics");
  EXPECT_EQ(sample(response, "vkrot_requests_total", {"method=\"Rotate\"", "code=\"OK\""}), 3);
  EXPECT_EQ(sample(response, "vkrot_device_submits_total"), 9);
  EXPECT_EQ(sample(response, "vkrot_queue_depth_requests"), 0);
  EXPECT_EQ(sample(metrics.text(), "vkrot_device_submits_total"), 9);

  metrics.setEngineStats({});
  EXPECT_TRUE(std::isnan(sample(metrics.text(), "vkrot_device_submits_total")));
}

TEST(Metrics, NoHttpAndBadAddresses) {
  Metrics none("");
  EXPECT_EQ(none.boundAddress(), "");
  none.requestFinished("Info", 0, 0, 0);
  EXPECT_EQ(sample(none.text(), "vkrot_requests_total", {"method=\"Info\""}), 1);

  EXPECT_NE(errorOf([] { Metrics m("unix:/tmp/m.sock"); }).find("host:port"), std::string::npos);
  EXPECT_NE(errorOf([] { Metrics m("127.0.0.1:x"); }).find("'127.0.0.1:x'"), std::string::npos);
  EXPECT_NE(errorOf([] { Metrics m("[::1]:0"); }).find("IPv4 only"), std::string::npos);
  Metrics local("localhost:0");
  EXPECT_TRUE(local.boundAddress().starts_with("127.0.0.1:")) << local.boundAddress();
  EXPECT_TRUE(httpGet(local.boundAddress(), "/metrics").starts_with("HTTP/1.1 200"));
  // A port already taken.
  Metrics first("127.0.0.1:0");
  const std::string taken = first.boundAddress();
  const std::string message = errorOf([&] { Metrics second(taken); });
  EXPECT_NE(message.find("--metrics-listen '" + taken + "': cannot serve HTTP there"),
            std::string::npos)
      << message;
}

}  // namespace
