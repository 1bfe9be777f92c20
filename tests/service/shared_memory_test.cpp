// Shared memory through vkrot serve (lavapipe): a memfd registered once, then Rotate, Transform
// and Deskew on it in place with no point bytes on the socket; bounds checked; refused over TCP;
// and the metrics endpoint scraped over HTTP with a plain socket.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/mman.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cfloat>
#include <cmath>
#include <cstring>
#include <filesystem>

#include <gtest/gtest.h>

#include "service/server_process.hpp"
#include "service/service_client.hpp"
#include "support/double_reference.hpp"
#include "vkrot/bounds.hpp"

namespace vkrot::test {
namespace {

using namespace std::chrono_literals;
namespace v1 = vkrot::v1;

struct Memfd {
  explicit Memfd(std::size_t bytes) : size(bytes) {
    fd = ::memfd_create("vkrot-test", MFD_CLOEXEC);
    if (fd < 0 || ::ftruncate(fd, static_cast<off_t>(bytes)) != 0) throw std::runtime_error("memfd");
    data = ::mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
    if (data == MAP_FAILED) throw std::runtime_error("mmap");
  }
  ~Memfd() {
    ::munmap(data, size);
    ::close(fd);
  }
  int fd = -1;
  std::size_t size;
  void* data = nullptr;
};

TEST(ServiceSharedMemory, RotateInPlaceOnARegisteredMemfd) {
  ServerOptions o;
  o.flags = {"--backend", "vulkan", "--metrics-listen", "127.0.0.1:0"};
  ServerProcess server(o);
  ASSERT_TRUE(server.started()) << server.outcome().err;
  auto stub = v1::RotationService::NewStub(channelTo(server.unixAddress()));
  const std::size_t n = 10000;
  const auto p = randomPoints(n, 5);
  Memfd region(4096 + n * 12);
  std::memcpy(static_cast<char*>(region.data) + 4096, p.data(), n * 12);

  grpc::ClientContext c0;
  v1::InfoResponse info;
  ASSERT_TRUE(stub->Info(&c0, v1::InfoRequest(), &info).ok());
  EXPECT_TRUE(info.shared_memory());

  v1::RegisterRegionRequest reg;
  reg.set_memfd(region.fd);
  reg.set_size(region.size);
  grpc::ClientContext c1;
  v1::RegisterRegionResponse id;
  const grpc::Status rs = stub->RegisterRegion(&c1, reg, &id);
  ASSERT_TRUE(rs.ok()) << rs.error_message();
  EXPECT_NE(id.region_id(), 0u);

  v1::RotateRequest req;
  req.mutable_shared()->set_region_id(id.region_id());
  req.mutable_shared()->set_offset(4096);
  req.mutable_shared()->set_count(n);
  req.mutable_shared()->set_layout(v1::POINT_LAYOUT_XYZ_F32);
  for (double a : {0.0, 0.0, 1.0}) req.mutable_axis_angle()->add_axis(a);
  req.mutable_axis_angle()->set_angle(1.25);
  grpc::ClientContext c2;
  v1::PointsResponse resp;
  const grpc::Status s = stub->Rotate(&c2, req, &resp);
  ASSERT_TRUE(s.ok()) << s.error_message();
  EXPECT_EQ(resp.count(), n);
  EXPECT_TRUE(resp.points().data().empty());
  std::vector<glm::vec3> out(n);
  std::memcpy(out.data(), static_cast<char*>(region.data) + 4096, n * 12);
  for (std::size_t i = 0; i < n; ++i) {
    const glm::dvec3 e = rodriguesExact(glm::dvec3(0, 0, 1), 1.25, glm::dvec3(p[i]));
    const glm::dvec3 d = glm::dvec3(out[i]) - e;
    ASSERT_LE(std::sqrt(glm::dot(d, d)), bounds::kRotateEps * FLT_EPSILON * std::sqrt(glm::dot(e, e))) << i;
  }

  // Past the region's end: OUT_OF_RANGE; an unknown id: NOT_FOUND.
  req.mutable_shared()->set_offset(4096 + 12);
  grpc::ClientContext c3;
  EXPECT_EQ(stub->Rotate(&c3, req, &resp).error_code(), grpc::StatusCode::OUT_OF_RANGE);
  req.mutable_shared()->set_offset(4096);
  req.mutable_shared()->set_region_id(id.region_id() + 100);
  grpc::ClientContext c4;
  EXPECT_EQ(stub->Rotate(&c4, req, &resp).error_code(), grpc::StatusCode::NOT_FOUND);

  // Over TCP: no shared memory.
  auto tcp = v1::RotationService::NewStub(channelTo(server.tcpAddress()));
  req.mutable_shared()->set_region_id(id.region_id());
  grpc::ClientContext c5;
  const grpc::Status denied = tcp->Rotate(&c5, req, &resp);
  EXPECT_EQ(denied.error_code(), grpc::StatusCode::PERMISSION_DENIED) << denied.error_message();
  grpc::ClientContext c6;
  EXPECT_EQ(tcp->RegisterRegion(&c6, reg, &id).error_code(), grpc::StatusCode::PERMISSION_DENIED);

  // Metrics over HTTP (the start line names the bound address).
  const std::string& line = server.startLine();
  const std::size_t at = line.find("\"metrics\":\"127.0.0.1:");
  ASSERT_NE(at, std::string::npos) << line;
  const int port = std::atoi(line.c_str() + at + 21);
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  const std::string get = "GET /metrics HTTP/1.0\r\nHost: localhost\r\n\r\n";
  ASSERT_EQ(::write(fd, get.data(), get.size()), static_cast<ssize_t>(get.size()));
  std::string body;
  char buffer[4096];
  timeval tv{5, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  for (ssize_t k; (k = ::read(fd, buffer, sizeof buffer)) > 0;) body.append(buffer, std::size_t(k));
  ::close(fd);
  EXPECT_NE(body.find("vkrot_requests_total{"), std::string::npos) << body.substr(0, 2000);
  EXPECT_NE(body.find("method=\"Rotate\""), std::string::npos);
  EXPECT_NE(body.find("vkrot_points_processed_total"), std::string::npos);
}

// A real peer of another uid on the Unix socket. The socket is 0600 in a 0700 directory, so
// the test (root) first opens both up, then runs `vkrot loadgen --ops shared` as uid/gid 65534
// (setpriv): its Info works, its RegisterRegion must be refused with PERMISSION_DENIED naming
// both uids (SO_PEERCRED), and the server keeps serving its own uid. Needs root to change uid:
// skipped elsewhere, reported by ctest as skipped (SKIP_REGULAR_EXPRESSION), never as passed.
TEST(ServiceSharedMemory, APeerOfAnotherUidIsRefused) {
  if (::geteuid() != 0) GTEST_SKIP() << "needs root to run a client as another uid (CI runs as root)";
  ASSERT_EQ(::access("/usr/bin/setpriv", X_OK), 0) << "setpriv (util-linux) is needed";
  ServerOptions o;
  o.flags = {"--backend", "cpu-fast"};
  o.tcp = false;
  ServerProcess server(o);
  ASSERT_TRUE(server.started()) << server.outcome().err;
  const std::filesystem::path socket = server.unixAddress().substr(5);
  // The tool, copied where uid 65534 can run it (the build tree may not be reachable for it).
  const std::filesystem::path tool = server.dir() / "vkrot-copy";
  std::filesystem::copy_file(VKROT_CLI_PATH, tool);
  ASSERT_EQ(::chmod(tool.c_str(), 0755), 0);
  ASSERT_EQ(::chmod(server.dir().c_str(), 0711), 0);
  ASSERT_EQ(::chmod(socket.c_str(), 0666), 0);

  ChildOptions c;
  c.argv = {"/usr/bin/setpriv", "--reuid=65534", "--regid=65534", "--clear-groups", tool.string(),
            "loadgen", "--remote", server.unixAddress(), "--ops", "shared", "--calls", "2",
            "--clients", "1", "--sizes", "64"};
  c.setEnv["HOME"] = "/nonexistent";
  c.captureDir = server.dir() / "nobody";
  std::filesystem::create_directories(c.captureDir);
  Child child(c);
  const Outcome out = child.wait(std::chrono::seconds(60));
  EXPECT_TRUE(out.exited && out.code != 0) << out.describe() << "\n" << out.err;
  EXPECT_NE(out.err.find("PERMISSION_DENIED"), std::string::npos) << out.err;
  EXPECT_NE(out.err.find("this peer is uid 65534"), std::string::npos) << out.err;

  // The server is unharmed and its own uid still gets shared memory.
  auto stub = v1::RotationService::NewStub(channelTo(server.unixAddress()));
  grpc::ClientContext ctx;
  v1::InfoResponse info;
  ASSERT_TRUE(stub->Info(&ctx, v1::InfoRequest(), &info).ok());
  EXPECT_TRUE(info.shared_memory());
  EXPECT_EQ(server.stop().code, 0) << server.stderrText();
}

}  // namespace
}  // namespace vkrot::test
