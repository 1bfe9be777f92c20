// vkrot_service_transport: listen addresses and the loopback rule; the Unix listener with a real
// grpc::Server (peer credentials, socket mode, stale and live sockets, 10 000 connections opened
// and dropped). Regions: transport_regions_test.cpp; metrics: transport_metrics_test.cpp.
#include <dirent.h>
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <grpcpp/grpcpp.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "service/listen_address.hpp"
#include "service/unix_listener.hpp"
#include "transport_test_support.hpp"
#include "vkrot/v1/rotation.grpc.pb.h"

namespace {

using vkrot::service::ListenAddress;
using vkrot::service::parseListenAddress;
using vkrot::service::UnixListener;
using vkrot::service::test::errorOf;
using Clock = std::chrono::steady_clock;

// A fresh directory for sockets, removed with its contents at the end.
class TempDir {
 public:
  TempDir() {
    char pattern[] = "/tmp/vkrot-transport-XXXXXX";
    const char* made = mkdtemp(pattern);
    if (made == nullptr) throw std::runtime_error("mkdtemp failed");
    path_ = made;
  }
  ~TempDir() { std::system(("rm -rf '" + path_ + "'").c_str()); }
  std::string file(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

int openFdCount() {
  int n = 0;
  DIR* dir = opendir("/proc/self/fd");
  while (dirent* entry = readdir(dir)) {
    if (entry->d_name[0] != '.') ++n;
  }
  closedir(dir);
  return n - 1;  // the directory stream's own fd
}

// ------------------------------------------------------------------------------ addresses

TEST(ListenAddress, ParsesUnixAndTcpForms) {
  ListenAddress a = parseListenAddress("unix:/run/user/1000/vkrot.sock");
  EXPECT_EQ(a.kind, ListenAddress::Kind::Unix);
  EXPECT_EQ(a.path, "/run/user/1000/vkrot.sock");
  EXPECT_EQ(a.grpcTarget(), "unix:/run/user/1000/vkrot.sock");
  EXPECT_EQ(a.text, "unix:/run/user/1000/vkrot.sock");
  EXPECT_EQ(parseListenAddress("unix:///tmp/x.sock").path, "/tmp/x.sock");
  EXPECT_EQ(parseListenAddress("unix:relative.sock").path, "relative.sock");

  a = parseListenAddress("127.0.0.1:0");
  EXPECT_EQ(a.kind, ListenAddress::Kind::Tcp);
  EXPECT_EQ(a.host, "127.0.0.1");
  EXPECT_EQ(a.port, 0);
  EXPECT_EQ(a.grpcTarget(), "127.0.0.1:0");
  a = parseListenAddress("[::1]:50051");
  EXPECT_EQ(a.host, "[::1]");
  EXPECT_EQ(a.port, 50051);
  EXPECT_EQ(a.grpcTarget(), "[::1]:50051");
  a = parseListenAddress("localhost:65535");
  EXPECT_EQ(a.host, "localhost");
  EXPECT_EQ(a.port, 65535);
  EXPECT_EQ(parseListenAddress("0.0.0.0:8080").host, "0.0.0.0");
}

TEST(ListenAddress, RejectsMalformedAddressesByName) {
  const auto rejects = [](const std::string& text, const std::string& why) {
    const std::string message = errorOf([&] { parseListenAddress(text); });
    EXPECT_NE(message.find("'" + text + "'"), std::string::npos) << text << ": " << message;
    EXPECT_NE(message.find(why), std::string::npos) << text << ": " << message;
  };
  rejects("", "port is missing");
  rejects("unix:", "path is empty");
  rejects("unix://relative", "absolute path");
  rejects("unix:/" + std::string(200, 'a'), "at most 107");
  rejects("localhost", "port is missing");
  rejects("localhost:", "port is missing");
  rejects(":50051", "host is empty");
  rejects("localhost:http", "not a number");
  rejects("localhost:-1", "not a number");
  rejects("localhost:65536", "above 65535");
  rejects("localhost:1234567", "not a number");
  rejects("::1:50051", "in brackets");
  rejects("[::1]50051", "port is missing");
  rejects("[::1", "closing ']'");
  rejects("[]:1", "host is empty");
  rejects("[localhost]:1", "not an IPv6 address");
  rejects("tcp://127.0.0.1:1", "unknown scheme 'tcp://'");
  rejects("dns:localhost:1", "unknown scheme");
}

TEST(ListenAddress, LoopbackRule) {
  EXPECT_TRUE(parseListenAddress("unix:/tmp/x.sock").loopback());
  EXPECT_TRUE(parseListenAddress("127.0.0.1:1").loopback());
  EXPECT_TRUE(parseListenAddress("127.4.5.6:1").loopback());
  EXPECT_TRUE(parseListenAddress("[::1]:1").loopback());
  EXPECT_TRUE(parseListenAddress("[::ffff:127.0.0.1]:1").loopback());
  EXPECT_TRUE(parseListenAddress("localhost:1").loopback());
  EXPECT_FALSE(parseListenAddress("0.0.0.0:1").loopback());
  EXPECT_FALSE(parseListenAddress("[::]:1").loopback());
  EXPECT_FALSE(parseListenAddress("10.1.2.3:1").loopback());
  EXPECT_FALSE(parseListenAddress("[2001:db8::1]:1").loopback());
  EXPECT_FALSE(parseListenAddress("[::ffff:10.0.0.1]:1").loopback());
  EXPECT_FALSE(parseListenAddress("no-such-host.invalid:1").loopback());
}

TEST(ListenAddress, DefaultSocketPath) {
  const char* saved = std::getenv("XDG_RUNTIME_DIR");
  const std::string savedValue = saved ? saved : "";
  setenv("XDG_RUNTIME_DIR", "/run/user/4242", 1);
  EXPECT_EQ(vkrot::service::defaultSocketPath(), "/run/user/4242/vkrot.sock");
  unsetenv("XDG_RUNTIME_DIR");
  const std::string dir = "/tmp/vkrot-" + std::to_string(getuid());
  EXPECT_EQ(vkrot::service::defaultSocketPath(), dir + "/vkrot.sock");
  struct stat st {};
  ASSERT_EQ(lstat(dir.c_str(), &st), 0);
  EXPECT_TRUE(S_ISDIR(st.st_mode));
  EXPECT_EQ(st.st_mode & 0777, 0700u);
  EXPECT_EQ(st.st_uid, getuid());
  if (saved) setenv("XDG_RUNTIME_DIR", savedValue.c_str(), 1);
}

// ------------------------------------------------------------------------------ Unix listener

// Info answers with the caller's identity as the listener knows it, in `description`:
// "<peer string> <pid> <uid> <gid>" (pid -1 when peerOf knows nothing).
class PeerService final : public vkrot::v1::RotationService::CallbackService {
 public:
  explicit PeerService(const UnixListener*& listener) : listener_(listener) {}
  grpc::ServerUnaryReactor* Empty(grpc::CallbackServerContext* context,
                                  const vkrot::v1::EmptyRequest*,
                                  vkrot::v1::EmptyResponse*) override {
    auto* reactor = context->DefaultReactor();
    reactor->Finish(grpc::Status::OK);
    return reactor;
  }
  grpc::ServerUnaryReactor* Info(grpc::CallbackServerContext* context,
                                 const vkrot::v1::InfoRequest*,
                                 vkrot::v1::InfoResponse* response) override {
    const auto peer = listener_ ? listener_->peerOf(context->peer()) : std::nullopt;
    std::ostringstream out;
    out << context->peer() << ' ' << (peer ? peer->pid : -1) << ' ' << (peer ? peer->uid : 0)
        << ' ' << (peer ? peer->gid : 0);
    response->set_description(out.str());
    response->set_shared_memory(peer.has_value());
    auto* reactor = context->DefaultReactor();
    reactor->Finish(grpc::Status::OK);
    return reactor;
  }

 private:
  const UnixListener*& listener_;
};

// A grpc::Server with no ports of its own, fed by a UnixListener (and optionally a TCP port).
struct TestServer {
  const UnixListener* listenerForService = nullptr;
  PeerService service{listenerForService};
  std::unique_ptr<grpc::Server> server;
  std::unique_ptr<UnixListener> listener;
  int tcpPort = 0;

  // maxReceive: grpc::ServerBuilder::SetMaxReceiveMessageSize, when positive.
  explicit TestServer(const std::string& path, bool tcp = false, int maxReceive = 0) {
    grpc::ServerBuilder builder;
    if (tcp) builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &tcpPort);
    if (maxReceive > 0) builder.SetMaxReceiveMessageSize(maxReceive);
    builder.RegisterService(&service);
    server = builder.BuildAndStart();
    if (!server) throw std::runtime_error("BuildAndStart failed");
    listener = std::make_unique<UnixListener>(path);
    listenerForService = listener.get();
    listener->start(*server);
  }
  ~TestServer() {
    listener->stop();
    server->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(2));
    listenerForService = nullptr;
    listener.reset();
  }
};

std::unique_ptr<vkrot::v1::RotationService::Stub> stubFor(const std::string& target) {
  return vkrot::v1::RotationService::NewStub(
      grpc::CreateChannel(target, grpc::InsecureChannelCredentials()));
}

grpc::Status callEmpty(vkrot::v1::RotationService::Stub& stub) {
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(5));
  vkrot::v1::EmptyRequest request;
  vkrot::v1::EmptyResponse response;
  return stub.Empty(&context, request, &response);
}

std::string callInfo(vkrot::v1::RotationService::Stub& stub) {
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(5));
  vkrot::v1::InfoRequest request;
  vkrot::v1::InfoResponse response;
  const grpc::Status status = stub.Info(&context, request, &response);
  EXPECT_TRUE(status.ok()) << status.error_message();
  return response.description();
}

// connect() to a Unix socket path; the fd, or -1 with errno set.
int connectUnix(const std::string& path) {
  const int fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  std::strncpy(address.sun_path, path.c_str(), sizeof(address.sun_path) - 1);
  if (connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof(address)) != 0) {
    const int error = errno;
    close(fd);
    errno = error;
    return -1;
  }
  return fd;
}

TEST(UnixListener, PeerOfGivesThisProcessCredentials) {
  TempDir dir;
  TestServer server(dir.file("s.sock"), /*tcp=*/true);
  auto stub = stubFor("unix:" + dir.file("s.sock"));
  std::istringstream in(callInfo(*stub));
  std::string peer;
  long pid = 0, uid = 0, gid = 0;
  in >> peer >> pid >> uid >> gid;
  // gRPC 1.51 names a channel made from an fd "fd:<n>".
  EXPECT_TRUE(peer.starts_with("fd:")) << peer;
  EXPECT_EQ(pid, getpid());
  EXPECT_EQ(uid, static_cast<long>(getuid()));
  EXPECT_EQ(gid, static_cast<long>(getgid()));
  EXPECT_EQ(server.listener->connectionsAccepted(), 1u);

  // The same service over TCP: no credentials.
  auto tcp = stubFor("127.0.0.1:" + std::to_string(server.tcpPort));
  std::istringstream tcpIn(callInfo(*tcp));
  tcpIn >> peer >> pid;
  EXPECT_TRUE(peer.starts_with("ipv4:")) << peer;
  EXPECT_EQ(pid, -1);

  const UnixListener& listener = *server.listener;
  EXPECT_FALSE(listener.peerOf("ipv4:127.0.0.1:5000"));
  EXPECT_FALSE(listener.peerOf("unix:/tmp/x"));
  EXPECT_FALSE(listener.peerOf("fd:"));
  EXPECT_FALSE(listener.peerOf("fd:12x"));
  EXPECT_FALSE(listener.peerOf("fd:-3"));
  EXPECT_FALSE(listener.peerOf("fd:999999"));
}

TEST(UnixListener, SocketIsMode0600AndRemovedAtTheEnd) {
  TempDir dir;
  const std::string path = dir.file("m.sock");
  {
    const mode_t old = umask(0);  // the listener must not rely on the umask
    UnixListener listener(path);
    umask(old);
    struct stat st {};
    ASSERT_EQ(lstat(path.c_str(), &st), 0);
    EXPECT_TRUE(S_ISSOCK(st.st_mode));
    EXPECT_EQ(st.st_mode & 0777, 0600u);
    EXPECT_EQ(listener.path(), path);
  }
  struct stat st {};
  EXPECT_NE(lstat(path.c_str(), &st), 0);
}

TEST(UnixListener, StaleSocketReplacedLiveOneRefused) {
  TempDir dir;
  const std::string path = dir.file("x.sock");
  {  // A stale socket file: bound once, its process gone.
    const int fd = socket(AF_UNIX, SOCK_STREAM, 0);
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    std::strcpy(address.sun_path, path.c_str());
    ASSERT_EQ(bind(fd, reinterpret_cast<const sockaddr*>(&address), sizeof(address)), 0);
    close(fd);
  }
  TestServer first(path);
  auto stub = stubFor("unix:" + path);
  EXPECT_TRUE(callEmpty(*stub).ok());

  const std::string message = errorOf([&] { UnixListener second(path); });
  EXPECT_NE(message.find("another server is listening on '" + path + "'"), std::string::npos)
      << message;
  EXPECT_TRUE(callEmpty(*stub).ok()) << "the refused second listener must not disturb the first";

  const std::string file = dir.file("plain");
  std::system(("echo data > '" + file + "'").c_str());
  const std::string notSocket = errorOf([&] { UnixListener third(file); });
  EXPECT_NE(notSocket.find("'" + file + "' exists and is not a socket"), std::string::npos)
      << notSocket;
  struct stat st {};
  ASSERT_EQ(stat(file.c_str(), &st), 0);
  EXPECT_EQ(st.st_size, 5) << "a file that is not a socket is left alone";

  EXPECT_NE(errorOf([&] { UnixListener tooLong("/tmp/" + std::string(120, 'y')); })
                .find("must be 1 to 107"),
            std::string::npos);
}

// A live server that is not accepting (its backlog full) is live: refused at once, not waited on.
TEST(UnixListener, BusyLiveSocketRefusedAtOnce) {
  TempDir dir;
  const std::string path = dir.file("busy.sock");
  const int busy = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  std::strcpy(address.sun_path, path.c_str());
  ASSERT_EQ(bind(busy, reinterpret_cast<const sockaddr*>(&address), sizeof(address)), 0);
  ASSERT_EQ(listen(busy, 0), 0);
  std::vector<int> waiting;  // connections that fill the backlog, never accepted
  bool full = false;
  for (int i = 0; i < 64 && !full; ++i) {
    const int fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
    const int rc = connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof(address));
    waiting.push_back(fd);
    full = rc != 0 && errno == EAGAIN;
  }
  ASSERT_TRUE(full) << "the backlog never filled";
  const auto start = Clock::now();
  const std::string message = errorOf([&] { UnixListener second(path); });
  EXPECT_NE(message.find("another server is listening on '" + path + "'"), std::string::npos)
      << message;
  EXPECT_LT(Clock::now() - start, std::chrono::seconds(2));
  for (const int fd : waiting) close(fd);
  close(busy);
}

// The server's channel arguments (here the message limit behind --max-message-bytes) hold on the
// connections the listener hands over, as on the server's own ports.
TEST(UnixListener, ServerLimitsApplyToItsConnections) {
  TempDir dir;
  TestServer server(dir.file("l.sock"), /*tcp=*/false, /*maxReceive=*/4096);
  auto stub = stubFor("unix:" + dir.file("l.sock"));
  const auto rotate = [&](std::size_t bytes) {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(5));
    vkrot::v1::RotateRequest request;
    request.mutable_points()->set_data(std::string(bytes, '\0'));
    vkrot::v1::PointsResponse response;
    return stub->Rotate(&context, request, &response).error_code();
  };
  EXPECT_EQ(rotate(1200), grpc::StatusCode::UNIMPLEMENTED);  // reached the (absent) method
  EXPECT_EQ(rotate(12000), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_TRUE(callEmpty(*stub).ok());
}

TEST(UnixListener, StopRefusesNewConnectionsKeepsTheServer) {
  TempDir dir;
  const std::string path = dir.file("d.sock");
  TestServer server(path, /*tcp=*/true);
  auto unixStub = stubFor("unix:" + path);
  EXPECT_TRUE(callEmpty(*unixStub).ok());
  server.listener->stop();
  server.listener->stop();  // idempotent
  EXPECT_EQ(connectUnix(path), -1);
  EXPECT_EQ(errno, ECONNREFUSED);
  // The connection made before stop() is gRPC's now and still answers.
  EXPECT_TRUE(callEmpty(*unixStub).ok());
}

TEST(UnixListener, TenThousandConnectionsOpenedAndDropped) {
  TempDir dir;
  const std::string path = dir.file("c.sock");
  TestServer server(path);
  auto stub = stubFor("unix:" + path);
  ASSERT_TRUE(callEmpty(*stub).ok());
  const int fdsBefore = openFdCount();
  const std::uint64_t acceptedBefore = server.listener->connectionsAccepted();

  constexpr int kConnections = 10000;
  // HTTP/2's client preface and a SETTINGS frame, then nothing: a client that dies mid-handshake.
  static const char kPreface[] = "PRI * HTTP/2.0\r\n\r\nSM\r\n\r\n\0\0\0\4\0\0\0\0\0";
  const auto deadline = Clock::now() + std::chrono::seconds(60);
  for (int i = 0; i < kConnections; ++i) {
    const int fd = connectUnix(path);
    ASSERT_GE(fd, 0) << "connection " << i << ": " << std::strerror(errno);
    if (i % 3 == 1) {
      ASSERT_GT(write(fd, kPreface, sizeof(kPreface) - 1), 0);
    } else if (i % 3 == 2) {
      ASSERT_GT(write(fd, "garbage\n", 8), 0);
    }
    close(fd);
    // Keep the server's open connections bounded (a few hundred) whatever its pace.
    while (server.listener->connectionsAccepted() - acceptedBefore + 200 <
           static_cast<std::uint64_t>(i)) {
      ASSERT_LT(Clock::now(), deadline) << "the listener stopped accepting at " << i;
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    ASSERT_LT(Clock::now(), deadline) << "10 000 connections took over 60 s (at " << i << ")";
  }
  while (server.listener->connectionsAccepted() - acceptedBefore < kConnections) {
    ASSERT_LT(Clock::now(), deadline);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_EQ(server.listener->connectionsAccepted() - acceptedBefore,
            static_cast<std::uint64_t>(kConnections));
  // gRPC closes each dropped connection's fd: the count comes back down.
  int fdsAfter = openFdCount();
  while (fdsAfter > fdsBefore && Clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    fdsAfter = openFdCount();
  }
  std::printf("open fds: %d before, %d after\n", fdsBefore, fdsAfter);
  EXPECT_LE(fdsAfter, fdsBefore) << "fds leaked: " << fdsBefore << " before, " << fdsAfter;
  // The server still answers, on the old connection and on a new one.
  EXPECT_TRUE(callEmpty(*stub).ok());
  auto fresh = stubFor("unix:" + path);
  EXPECT_TRUE(callEmpty(*fresh).ok());
}

}  // namespace
