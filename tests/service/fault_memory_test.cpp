// Fault tests of vkrot serve with its memory bound (MemoryBound, server_process.hpp): after each
// the server still answers and its peak RSS (VmHWM) is within the bound for its flags.
//   - 10 000 connections opened and dropped (Unix socket and TCP loopback);
//   - streams abandoned after a few chunks (the call dropped without WritesDone or Finish);
//   - a client process killed (SIGKILL) in the middle of streamed calls;
//   - oversized unary messages from concurrent callers, each refused;
//   - a full queue hammered by concurrent callers, each refused or served.
// The servers here run with small limits so that the bound is tight enough to mean something.
#include <fcntl.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <netinet/in.h>
#include <arpa/inet.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <thread>

#include <gtest/gtest.h>

#include "service/memory_check.hpp"
#include "service/server_process.hpp"
#include "service/service_client.hpp"

namespace vkrot::test {
namespace {

using namespace std::chrono_literals;
namespace v1 = vkrot::v1;

// Small limits: a 32 MiB queue, 1 MiB messages, 4 workers, the SIMD CPU backend (no staging).
const std::vector<std::string> kSmall = {"--backend", "cpu-fast", "--workers", "4", "--max-queue-bytes",
                                         "33554432", "--max-message-bytes", "1048576"};

ServerOptions small(bool tcp) {
  ServerOptions o;
  o.flags = kSmall;
  o.tcp = tcp;
  return o;
}

std::size_t openFds(pid_t pid) {
  std::size_t n = 0;
  std::error_code ec;
  for (auto it = std::filesystem::directory_iterator("/proc/" + std::to_string(pid) + "/fd", ec);
       !ec && it != std::filesystem::directory_iterator(); it.increment(ec)) {
    ++n;
  }
  return n;
}

int connectUnix(const std::string& path) {
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  std::snprintf(a.sun_path, sizeof a.sun_path, "%s", path.c_str());
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

int connectTcp(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

v1::RotateRequest rotateOf(const std::vector<glm::vec3>& p) {
  v1::RotateRequest r;
  r.mutable_points()->set_layout(v1::POINT_LAYOUT_XYZ_F32);
  r.mutable_points()->set_data(bytesOf(p));
  for (double a : {0.0, 0.0, 1.0}) r.mutable_axis_angle()->add_axis(a);
  r.mutable_axis_angle()->set_angle(0.5);
  return r;
}

TEST(ServiceFaultMemory, TenThousandConnectionsOpenedAndDropped) {
  ServerProcess server(small(true));
  ASSERT_TRUE(server.started()) << server.outcome().err;
  const std::string path = server.unixAddress().substr(5);
  const int port = std::atoi(server.tcpAddress().c_str() + server.tcpAddress().rfind(':') + 1);
  const std::size_t fdsBefore = openFds(server.pid());
  // Half on each transport, 100 open at a time; every fourth one sends the HTTP/2 preface and
  // a few garbage bytes before it goes.
  int failed = 0;
  static const char kPreface[] = "PRI * HTTP/2.0\r\n\r\nSM\r\n\r\n\x00\x00\x04garbage";
  for (int batch = 0; batch < 100; ++batch) {
    std::vector<int> fds;
    for (int i = 0; i < 100; ++i) {
      const int fd = batch % 2 == 0 ? connectUnix(path) : connectTcp(port);
      if (fd < 0) {
        failed++;
        continue;
      }
      if (i % 4 == 0) (void)!::write(fd, kPreface, sizeof kPreface - 1);
      fds.push_back(fd);
    }
    for (int fd : fds) ::close(fd);
  }
  EXPECT_EQ(failed, 0);
  expectServingWithinBound(server, server.unixAddress(), MemoryBound::forFlags(kSmall));
  expectServingWithinBound(server, server.tcpAddress(), MemoryBound::forFlags(kSmall));
  // Every dropped connection's fd is closed again (in a bounded time).
  std::size_t fds = openFds(server.pid());
  for (int i = 0; i < 500 && fds > fdsBefore + 16; ++i) {
    std::this_thread::sleep_for(10ms);
    fds = openFds(server.pid());
  }
  EXPECT_LE(fds, fdsBefore + 16) << "before " << fdsBefore;
  const Outcome& o = server.stop();
  EXPECT_TRUE(o.exited && o.code == 0) << o.describe() << "\n" << o.err;
}

TEST(ServiceFaultMemory, StreamsAbandonedAfterAFewChunks) {
  ServerProcess server(small(false));
  ASSERT_TRUE(server.started()) << server.outcome().err;
  const auto p = randomPoints(40000, 5);  // 480,000 B a chunk
  for (int round = 0; round < 30; ++round) {
    auto channel = channelTo(server.unixAddress());
    auto stub = v1::RotationService::NewStub(channel);
    auto ctx = std::make_unique<grpc::ClientContext>();
    ctx->set_deadline(in(20s));
    auto stream = stub->RotateStream(ctx.get());
    v1::PointsResponse resp;
    for (int i = 0; i < 3; ++i) {
      ASSERT_TRUE(stream->Write(rotateOf(p))) << round << " " << i;
      if (i < 2) {
        ASSERT_TRUE(stream->Read(&resp)) << round << " " << i;
      }
    }
    // Abandoned: one answer unread, no WritesDone, no Finish; the call is dropped with its
    // context (round % 3 == 0), cancelled first, or its channel goes too.
    if (round % 3 == 1) ctx->TryCancel();
    stream.reset();
    ctx.reset();
    if (round % 3 == 2) channel.reset();
  }
  // A complete stream still works.
  {
    auto stub = v1::RotationService::NewStub(channelTo(server.unixAddress()));
    grpc::ClientContext ctx;
    ctx.set_deadline(in(20s));
    auto stream = stub->RotateStream(&ctx);
    v1::PointsResponse resp;
    for (int i = 0; i < 3; ++i) {
      ASSERT_TRUE(stream->Write(rotateOf(p)));
      ASSERT_TRUE(stream->Read(&resp));
      EXPECT_EQ(resp.points().data().size(), p.size() * 12);
    }
    stream->WritesDone();
    EXPECT_TRUE(stream->Finish().ok());
  }
  expectServingWithinBound(server, server.unixAddress(), MemoryBound::forFlags(kSmall));
  const Outcome& o = server.stop();
  EXPECT_TRUE(o.exited && o.code == 0) << o.describe() << "\n" << o.err;
}

TEST(ServiceFaultMemory, ClientProcessKilledMidStream) {
  ServerProcess server(small(false));
  ASSERT_TRUE(server.started()) << server.outcome().err;
  // `vkrot loadgen` sending 300,000-point calls (3.6 MB, in 1 MiB chunks) through the streaming
  // RPCs from 4 clients, killed with SIGKILL while its streams are open.
  for (int round = 0; round < 3; ++round) {
    TempDir dir("vkrot-killed-client");
    ChildOptions c;
    c.argv = {VKROT_CLI_PATH, "loadgen", "--remote", server.unixAddress(), "--clients", "4",
              "--duration", "30", "--ops", "rotate,transform,deskew", "--sizes", "300000",
              "--stream-fraction", "1", "--quiet", "--seed", std::to_string(round + 1)};
    c.captureDir = dir.dir();
    Child client(c);
    std::this_thread::sleep_for(std::chrono::milliseconds(800 + 300 * round));
    ASSERT_TRUE(client.running()) << readWholeFile(dir.dir() / "stderr");
    ::kill(client.pid(), SIGKILL);
    const Outcome killed = client.wait(std::chrono::seconds(10));
    EXPECT_FALSE(killed.exited);
  }
  expectServingWithinBound(server, server.unixAddress(), MemoryBound::forFlags(kSmall, 4, 64 << 10));
  const Outcome& o = server.stop();
  EXPECT_TRUE(o.exited && o.code == 0) << o.describe() << "\n" << o.err;
}

TEST(ServiceFaultMemory, OversizedMessagesFromConcurrentCallers) {
  ServerProcess server(small(false));
  ASSERT_TRUE(server.started()) << server.outcome().err;
  constexpr int kThreads = 8;
  // 3 MiB: three times --max-message-bytes, under gRPC's own limit (4x + 1 MiB), so the
  // service's check answers, naming the flag.
  const v1::RotateRequest big = rotateOf(randomPoints(262144, 6));
  std::atomic<int> refused{0}, other{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&] {
      auto stub = v1::RotationService::NewStub(channelTo(server.unixAddress()));
      for (int i = 0; i < 15; ++i) {
        grpc::ClientContext ctx;
        ctx.set_deadline(in(20s));
        v1::PointsResponse resp;
        const grpc::Status s = stub->Rotate(&ctx, big, &resp);
        (s.error_code() == grpc::StatusCode::RESOURCE_EXHAUSTED &&
                 s.error_message().find("--max-message-bytes") != std::string::npos
             ? refused
             : other)++;
      }
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_EQ(refused.load(), kThreads * 15);
  EXPECT_EQ(other.load(), 0);
  expectServingWithinBound(server, server.unixAddress(), MemoryBound::forFlags(kSmall, kThreads, 3200000));
  const Outcome& o = server.stop();
  EXPECT_TRUE(o.exited && o.code == 0) << o.describe() << "\n" << o.err;
}

TEST(ServiceFaultMemory, FullQueueHammeredByConcurrentCallers) {
  // Room for about four 87,000-point calls (2 x 1 MB each) at once; 16 callers.
  const std::vector<std::string> flags = {"--backend", "cpu", "--workers", "2", "--max-queue-bytes",
                                          "8388608", "--max-message-bytes", "1048576"};
  ServerOptions so;
  so.flags = flags;
  so.tcp = false;
  ServerProcess server(so);
  ASSERT_TRUE(server.started()) << server.outcome().err;
  constexpr int kThreads = 16;
  const auto p = randomPoints(87000, 7);
  const v1::RotateRequest req = rotateOf(p);
  std::atomic<int> ok{0}, full{0}, other{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&] {
      auto stub = v1::RotationService::NewStub(channelTo(server.unixAddress()));
      for (int i = 0; i < 25; ++i) {
        grpc::ClientContext ctx;
        ctx.set_deadline(in(30s));
        v1::PointsResponse resp;
        const grpc::Status s = stub->Rotate(&ctx, req, &resp);
        if (s.ok() && resp.points().data().size() == p.size() * 12) ok++;
        else if (s.error_code() == grpc::StatusCode::RESOURCE_EXHAUSTED) full++;
        else other++;
      }
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_GT(ok.load(), 0);
  EXPECT_EQ(other.load(), 0);
  EXPECT_EQ(ok + full, kThreads * 25);
  expectServingWithinBound(server, server.unixAddress(), MemoryBound::forFlags(flags, kThreads, 1100000));
  const Outcome& o = server.stop();
  EXPECT_TRUE(o.exited && o.code == 0) << o.describe() << "\n" << o.err;
}

}  // namespace
}  // namespace vkrot::test
