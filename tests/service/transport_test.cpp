// vkrot_service_transport: listen addresses and the loopback rule; the Unix listener with a real
// grpc::Server (peer credentials, socket mode, stale and live sockets, 10 000 connections opened
// and dropped); shared-memory regions (bounds, uid, limits, views outliving unregistration);
// metrics scraped over HTTP with a plain socket.
#include <dirent.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/mman.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <grpcpp/grpcpp.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <sstream>
#include <string>
#include <thread>

#include "service/listen_address.hpp"
#include "service/metrics.hpp"
#include "service/regions.hpp"
#include "service/unix_listener.hpp"
#include "vkrot/error.hpp"
#include "vkrot/v1/rotation.grpc.pb.h"

namespace {

using vkrot::service::ListenAddress;
using vkrot::service::Metrics;
using vkrot::service::parseListenAddress;
using vkrot::service::PeerIdentity;
using vkrot::service::RegionError;
using vkrot::service::RegionRegistry;
using vkrot::service::UnixListener;
using Clock = std::chrono::steady_clock;

// The message of the vkrot::Error `f` throws ("" if it throws none).
template <class F>
std::string errorOf(F&& f) {
  try {
    f();
  } catch (const vkrot::Error& e) {
    return e.what();
  }
  return "";
}

template <class F>
RegionError::Reason reasonOf(F&& f) {
  try {
    f();
  } catch (const RegionError& e) {
    return e.reason();
  }
  ADD_FAILURE() << "no RegionError thrown";
  return RegionError::Reason::Invalid;
}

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

  explicit TestServer(const std::string& path, bool tcp = false) {
    grpc::ServerBuilder builder;
    if (tcp) builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &tcpPort);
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

// ------------------------------------------------------------------------------ regions

PeerIdentity self() { return PeerIdentity{getpid(), getuid(), getgid()}; }

// A memfd of `size` bytes holding byte i = i % 251, mapped here too.
struct TestMemfd {
  int fd;
  std::size_t size;
  std::byte* data;
  explicit TestMemfd(std::size_t bytes, const char* name = "vkrot-transport-test") : size(bytes) {
    fd = memfd_create(name, MFD_CLOEXEC);
    if (fd < 0 || ftruncate(fd, static_cast<off_t>(size)) != 0) throw std::runtime_error("memfd");
    void* p = mmap(nullptr, size, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
    if (p == MAP_FAILED) throw std::runtime_error("mmap");
    data = static_cast<std::byte*>(p);
    for (std::size_t i = 0; i < size; ++i) data[i] = static_cast<std::byte>(i % 251);
  }
  ~TestMemfd() {
    munmap(data, size);
    close(fd);
  }
};

// How many mappings of memfds named `name` this process has.
int mappingsOf(const std::string& name) {
  FILE* maps = std::fopen("/proc/self/maps", "r");
  char line[4096];
  int n = 0;
  while (std::fgets(line, sizeof(line), maps)) {
    if (std::strstr(line, ("/memfd:" + name).c_str())) ++n;
  }
  std::fclose(maps);
  return n;
}

TEST(Regions, MemfdViewReadsAndWritesTheClientsMemory) {
  TestMemfd memfd(8192);
  RegionRegistry registry(4, 1 << 20);
  const std::uint64_t id = registry.registerMemfd(memfd.fd, 8192, self());
  EXPECT_NE(id, 0u);
  EXPECT_EQ(registry.count(), 1u);
  EXPECT_EQ(registry.bytes(), 8192u);
  RegionRegistry::View view = registry.view(id, 4096 + 7, 100, self());
  ASSERT_EQ(view.size, 100u);
  for (std::size_t i = 0; i < 100; ++i) {
    ASSERT_EQ(view.data[i], static_cast<std::byte>((4096 + 7 + i) % 251)) << i;
  }
  view.data[0] = std::byte{0xAB};  // written in place: the client sees it
  EXPECT_EQ(memfd.data[4096 + 7], std::byte{0xAB});
  memfd.data[4096 + 8] = std::byte{0xCD};
  EXPECT_EQ(view.data[1], std::byte{0xCD});
  // The whole region, and an empty view at its very end.
  EXPECT_EQ(registry.view(id, 0, 8192, self()).size, 8192u);
  EXPECT_EQ(registry.view(id, 8192, 0, self()).size, 0u);
  // A smaller region of the same file.
  const std::uint64_t part = registry.registerMemfd(memfd.fd, 100, self());
  EXPECT_NE(part, id);
  EXPECT_EQ(reasonOf([&] { registry.view(part, 50, 51, self()); }),
            RegionError::Reason::OutOfRange);
}

TEST(Regions, BoundsAreCheckedWithoutOverflow) {
  TestMemfd memfd(4096);
  RegionRegistry registry(4, 1 << 20);
  const std::uint64_t id = registry.registerMemfd(memfd.fd, 4096, self());
  constexpr std::uint64_t kMax = std::numeric_limits<std::uint64_t>::max();
  using R = RegionError::Reason;
  EXPECT_EQ(reasonOf([&] { registry.view(id, 4096, 1, self()); }), R::OutOfRange);
  EXPECT_EQ(reasonOf([&] { registry.view(id, 0, 4097, self()); }), R::OutOfRange);
  EXPECT_EQ(reasonOf([&] { registry.view(id, 4097, 0, self()); }), R::OutOfRange);
  EXPECT_EQ(reasonOf([&] { registry.view(id, kMax, 2, self()); }), R::OutOfRange);
  EXPECT_EQ(reasonOf([&] { registry.view(id, 16, kMax - 8, self()); }), R::OutOfRange);
  EXPECT_EQ(reasonOf([&] { registry.view(id, kMax, kMax, self()); }), R::OutOfRange);
  const std::string message = errorOf([&] { registry.view(id, 4000, 200, self()); });
  EXPECT_NE(message.find("bytes [4000, 4000 + 200) pass the end of region"), std::string::npos)
      << message;
  EXPECT_NE(message.find("(4096 bytes)"), std::string::npos) << message;
  EXPECT_EQ(reasonOf([&] { registry.view(id + 1000, 0, 1, self()); }), R::NotFound);
  EXPECT_EQ(reasonOf([&] { registry.view(0, 0, 1, self()); }), R::NotFound);

  // Truncated by the client after registration: an error, not a SIGBUS.
  ASSERT_EQ(ftruncate(memfd.fd, 1000), 0);
  EXPECT_EQ(reasonOf([&] { registry.view(id, 0, 2000, self()); }), R::OutOfRange);
  EXPECT_EQ(registry.view(id, 0, 1000, self()).size, 1000u);
}

TEST(Regions, OnlyTheServersUid) {
  TestMemfd memfd(4096);
  RegionRegistry registry(4, 1 << 20);
  PeerIdentity other = self();
  other.uid = getuid() + 1;  // as SO_PEERCRED would report another user
  using R = RegionError::Reason;
  EXPECT_EQ(reasonOf([&] { registry.registerMemfd(memfd.fd, 4096, other); }),
            R::PermissionDenied);
  const std::string message = errorOf([&] { registry.registerMemfd(memfd.fd, 4096, other); });
  EXPECT_NE(message.find("uid " + std::to_string(other.uid)), std::string::npos) << message;
  EXPECT_EQ(registry.count(), 0u);
  const std::uint64_t id = registry.registerMemfd(memfd.fd, 4096, self());
  EXPECT_EQ(reasonOf([&] { registry.view(id, 0, 16, other); }), R::PermissionDenied);
  EXPECT_EQ(reasonOf([&] { registry.unregister(id, other); }), R::PermissionDenied);
  EXPECT_EQ(registry.count(), 1u);
}

TEST(Regions, BadSizesAndDescriptors) {
  TestMemfd memfd(4096);
  RegionRegistry registry(4, 1 << 20);
  using R = RegionError::Reason;
  EXPECT_EQ(reasonOf([&] { registry.registerMemfd(memfd.fd, 0, self()); }), R::Invalid);
  const std::string big = errorOf([&] { registry.registerMemfd(memfd.fd, 4097, self()); });
  EXPECT_NE(big.find("size 4097 is more than the file's 4096 bytes"), std::string::npos) << big;
  EXPECT_EQ(reasonOf([&] { registry.registerMemfd(-1, 16, self()); }), R::Invalid);
  EXPECT_EQ(reasonOf([&] { registry.registerMemfd(987654, 16, self()); }), R::Invalid);
  int pipeFds[2];
  ASSERT_EQ(pipe(pipeFds), 0);
  const std::string notFile = errorOf([&] { registry.registerMemfd(pipeFds[0], 16, self()); });
  EXPECT_NE(notFile.find("memfd " + std::to_string(pipeFds[0]) + " of pid"), std::string::npos)
      << notFile;
  close(pipeFds[0]);
  close(pipeFds[1]);
  EXPECT_EQ(registry.count(), 0u);
  EXPECT_EQ(registry.bytes(), 0u);
}

TEST(Regions, CountAndByteLimits) {
  TestMemfd memfd(4096);
  using R = RegionError::Reason;
  {
    RegionRegistry registry(2, 1 << 20);
    const std::uint64_t a = registry.registerMemfd(memfd.fd, 4096, self());
    registry.registerMemfd(memfd.fd, 4096, self());
    EXPECT_EQ(reasonOf([&] { registry.registerMemfd(memfd.fd, 16, self()); }), R::Exhausted);
    EXPECT_NE(errorOf([&] { registry.registerMemfd(memfd.fd, 16, self()); }).find("--max-regions"),
              std::string::npos);
    registry.unregister(a, self());
    EXPECT_NE(registry.registerMemfd(memfd.fd, 16, self()), 0u);
    EXPECT_EQ(registry.count(), 2u);
  }
  {
    RegionRegistry registry(100, 6000);
    const std::uint64_t a = registry.registerMemfd(memfd.fd, 4096, self());
    EXPECT_EQ(reasonOf([&] { registry.registerMemfd(memfd.fd, 4096, self()); }), R::Exhausted);
    registry.registerMemfd(memfd.fd, 6000 - 4096, self());  // exactly up to the limit
    EXPECT_EQ(registry.bytes(), 6000u);
    EXPECT_EQ(reasonOf([&] { registry.registerMemfd(memfd.fd, 1, self()); }), R::Exhausted);
    registry.unregister(a, self());
    EXPECT_EQ(registry.bytes(), 6000u - 4096u);
    registry.registerMemfd(memfd.fd, 4096, self());
  }
}

TEST(Regions, UnregisterWhileAViewLives) {
  const std::string name = "vkrot-transport-keepalive";
  TestMemfd memfd(4096, name.c_str());
  const int mappedByTest = mappingsOf(name);
  RegionRegistry registry(4, 1 << 20);
  const std::uint64_t id = registry.registerMemfd(memfd.fd, 4096, self());
  EXPECT_EQ(mappingsOf(name), mappedByTest + 1);
  RegionRegistry::View view = registry.view(id, 100, 10, self());
  registry.unregister(id, self());
  EXPECT_EQ(registry.count(), 0u);
  EXPECT_EQ(reasonOf([&] { registry.view(id, 100, 10, self()); }), RegionError::Reason::NotFound);
  EXPECT_EQ(reasonOf([&] { registry.unregister(id, self()); }), RegionError::Reason::NotFound);
  // Still mapped: the request that took the view finishes on it.
  EXPECT_EQ(mappingsOf(name), mappedByTest + 1);
  EXPECT_EQ(view.data[0], static_cast<std::byte>(100 % 251));
  view.data[9] = std::byte{0x5A};
  EXPECT_EQ(memfd.data[109], std::byte{0x5A});
  view = {};
  EXPECT_EQ(mappingsOf(name), mappedByTest) << "the mapping goes with the last view";
}

TEST(Regions, ShmPaths) {
  const std::string name = "vkrot-transport-test-" + std::to_string(getpid());
  const std::string full = "/dev/shm/" + name;
  const int fd = open(full.c_str(), O_RDWR | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  ASSERT_GE(fd, 0) << std::strerror(errno);
  ASSERT_EQ(ftruncate(fd, 4096), 0);
  ASSERT_EQ(pwrite(fd, "hello", 5, 64), 5);
  RegionRegistry registry(8, 1 << 20);
  for (const std::string& path : {full, name, "/" + name}) {
    const std::uint64_t id = registry.registerShmPath(path, 4096, self());
    const RegionRegistry::View view = registry.view(id, 64, 5, self());
    EXPECT_EQ(std::string(reinterpret_cast<const char*>(view.data), 5), "hello") << path;
  }
  using R = RegionError::Reason;
  EXPECT_EQ(reasonOf([&] { registry.registerShmPath("/dev/shm/../etc/passwd", 1, self()); }),
            R::Invalid);
  EXPECT_EQ(reasonOf([&] { registry.registerShmPath("../" + name, 1, self()); }), R::Invalid);
  EXPECT_EQ(reasonOf([&] { registry.registerShmPath("/tmp/" + name, 1, self()); }), R::Invalid);
  EXPECT_EQ(reasonOf([&] { registry.registerShmPath("", 1, self()); }), R::Invalid);
  EXPECT_EQ(reasonOf([&] { registry.registerShmPath("/dev/shm/", 1, self()); }), R::Invalid);
  EXPECT_EQ(reasonOf([&] { registry.registerShmPath(name + "-missing", 1, self()); }),
            R::Invalid);
  EXPECT_EQ(reasonOf([&] { registry.registerShmPath(full, 4097, self()); }), R::Invalid);
  PeerIdentity other = self();
  other.uid = getuid() + 1;
  EXPECT_EQ(reasonOf([&] { registry.registerShmPath(full, 16, other); }), R::PermissionDenied);
  // A symbolic link under /dev/shm is not followed.
  const std::string link = full + "-link";
  ASSERT_EQ(symlink(full.c_str(), link.c_str()), 0);
  const std::string linked = errorOf([&] { registry.registerShmPath(link, 16, self()); });
  EXPECT_NE(linked.find(link), std::string::npos) << linked;
  unlink(link.c_str());
  unlink(full.c_str());
  close(fd);
  EXPECT_EQ(registry.count(), 3u);
}

// ------------------------------------------------------------------------------ metrics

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
