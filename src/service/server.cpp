#include "server.hpp"

#include <poll.h>
#include <signal.h>
#include <sys/eventfd.h>
#include <sys/signalfd.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <climits>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/grpcpp.h>
#include <grpcpp/health_check_service_interface.h>

#include "log.hpp"
#include "rotation_service.hpp"
#include "vkrot/error.hpp"

namespace vkrot::service {
namespace {

[[noreturn]] void badOption(const std::string& message) {
  throw Error(Error::Kind::InvalidArgument, message);
}

struct Address {
  bool unix = false;
  std::string path;  // Unix
  std::string host;  // TCP
  int port = 0;
  std::string text;
};

Address parseAddress(const std::string& text) {
  Address a;
  a.text = text;
  if (text.starts_with("unix:")) {
    a.unix = true;
    a.path = text.substr(5);
    if (a.path.empty()) badOption("--listen " + text + ": the Unix socket path is empty");
    return a;
  }
  const std::size_t colon = text.rfind(':');
  if (colon == std::string::npos || colon + 1 == text.size()) {
    badOption("--listen " + text + ": expected unix:PATH or host:port");
  }
  a.host = text.substr(0, colon);
  const std::string port = text.substr(colon + 1);
  char* end = nullptr;
  const long value = std::strtol(port.c_str(), &end, 10);
  if (*end != '\0' || value < 0 || value > 65535 || a.host.empty()) {
    badOption("--listen " + text + ": expected host:port with a port in 0..65535");
  }
  a.port = static_cast<int>(value);
  return a;
}

bool loopbackHost(std::string host) {
  if (host.starts_with("[") && host.ends_with("]")) host = host.substr(1, host.size() - 2);
  return host == "localhost" || host == "::1" || host.starts_with("127.");
}

std::string readPem(const std::string& path, const char* flag) {
  std::ifstream in(path, std::ios::binary);
  if (!in) badOption(std::string(flag) + " " + path + ": cannot be read");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A socket file at `path` that no server answers on is removed; a live one is an error.
void prepareSocketPath(const std::string& path) {
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0) return;
  if (!S_ISSOCK(st.st_mode)) badOption("--listen unix:" + path + ": exists and is not a socket");
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::strncpy(addr.sun_path, path.c_str(), sizeof addr.sun_path - 1);
  const bool live = ::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0;
  ::close(fd);
  if (live) badOption("--listen unix:" + path + ": another server answers on this socket");
  ::unlink(path.c_str());
}

std::string jsonList(const std::vector<std::string>& items) {
  std::string out = "[";
  for (std::size_t i = 0; i < items.size(); ++i) out += (i ? "," : "") + jsonQuote(items[i]);
  return out + "]";
}

int grpcLimit(std::uint64_t bytes) {
  // gRPC's own limit sits above --max-message-bytes, so that the service's check (whose message
  // names the flag) sees every request up to four times the limit.
  const std::uint64_t limit = bytes * 4 + (1u << 20);
  return limit > std::uint64_t(INT_MAX) ? INT_MAX : static_cast<int>(limit);
}

}  // namespace

std::string defaultListenAddress() {
  if (const char* dir = std::getenv("XDG_RUNTIME_DIR"); dir && *dir) {
    return "unix:" + std::string(dir) + "/vkrot.sock";
  }
  const std::string dir = "/tmp/vkrot-" + std::to_string(::getuid());
  if (::mkdir(dir.c_str(), 0700) != 0 && errno != EEXIST) {
    throw Error(Error::Kind::Io, "cannot make " + dir + ": " + std::strerror(errno));
  }
  ::chmod(dir.c_str(), 0700);
  return "unix:" + dir + "/vkrot.sock";
}

int runServer(const ServeOptions& options) {
  // Signals: blocked in every thread (all start after this), read from a signalfd here.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  const int signalFd = ::signalfd(-1, &signals, SFD_CLOEXEC);
  const int fatalFd = ::eventfd(0, EFD_CLOEXEC);
  if (signalFd < 0 || fatalFd < 0) throw Error(Error::Kind::Io, "signalfd/eventfd failed");

  if (options.logFormat != "text" && options.logFormat != "json") {
    badOption("--log-format " + options.logFormat + ": expected text or json");
  }
  Logger log(options.logFormat == "json");
  if (options.tlsCert.empty() != options.tlsKey.empty()) {
    badOption("--tls-cert and --tls-key go together");
  }
  if (!options.tlsClientCa.empty() && options.tlsCert.empty()) {
    badOption("--tls-client-ca needs --tls-cert and --tls-key");
  }
  const bool tls = !options.tlsCert.empty();

  std::vector<Address> addresses;
  for (const std::string& text : options.listen) addresses.push_back(parseAddress(text));
  if (addresses.empty()) addresses.push_back(parseAddress(defaultListenAddress()));
  for (const Address& a : addresses) {
    if (a.unix || loopbackHost(a.host)) continue;
    if (!tls && !options.insecure) {
      badOption("--listen " + a.text + ": not a loopback address; give --tls-cert and --tls-key "
                "(or --insecure to serve it in plain text)");
    }
    if (!tls) log.warn("--insecure: serving " + a.text + " without TLS");
  }

  std::shared_ptr<grpc::ServerCredentials> tcpCredentials = grpc::InsecureServerCredentials();
  if (tls) {
    grpc::SslServerCredentialsOptions ssl(
        options.tlsClientCa.empty() ? GRPC_SSL_DONT_REQUEST_CLIENT_CERTIFICATE
                                    : GRPC_SSL_REQUEST_AND_REQUIRE_CLIENT_CERTIFICATE_AND_VERIFY);
    ssl.pem_key_cert_pairs.push_back({readPem(options.tlsKey, "--tls-key"), readPem(options.tlsCert, "--tls-cert")});
    if (!options.tlsClientCa.empty()) ssl.pem_root_certs = readPem(options.tlsClientCa, "--tls-client-ca");
    tcpCredentials = grpc::SslServerCredentials(ssl);
  }

  ServiceCore core(options, log);
  core.start();
  RotationServiceImpl service(core);

  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  builder.SetMaxReceiveMessageSize(grpcLimit(options.maxMessageBytes));
  builder.SetMaxSendMessageSize(grpcLimit(options.maxMessageBytes));
  builder.RegisterService(&service);
  {
    std::vector<std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface>> interceptors;
    interceptors.push_back(core.tracker().factory());
    builder.experimental().SetInterceptorCreators(std::move(interceptors));
  }
  std::vector<int> ports(addresses.size(), 0);
  const mode_t oldMask = ::umask(0077);  // sockets made 0600
  for (std::size_t i = 0; i < addresses.size(); ++i) {
    const Address& a = addresses[i];
    if (a.unix) {
      prepareSocketPath(a.path);
      builder.AddListeningPort("unix:" + a.path, grpc::InsecureServerCredentials(), &ports[i]);
    } else {
      builder.AddListeningPort(a.host + ":" + std::to_string(a.port), tcpCredentials, &ports[i]);
    }
  }
  std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  ::umask(oldMask);
  if (!server) throw Error(Error::Kind::Io, "the gRPC server could not be started (an address in use?)");
  std::vector<std::string> bound;
  for (std::size_t i = 0; i < addresses.size(); ++i) {
    const Address& a = addresses[i];
    if (a.unix) {
      ::chmod(a.path.c_str(), 0600);
      bound.push_back("unix:" + a.path);
    } else {
      if (ports[i] == 0) {
        throw Error(Error::Kind::Io, "--listen " + a.text + ": cannot bind (address in use or unknown host)");
      }
      bound.push_back(a.host + ":" + std::to_string(ports[i]));
    }
  }

  grpc::HealthCheckServiceInterface* health = server->GetHealthCheckService();
  core.setServing = [health](bool serving) {
    if (health) health->SetServingStatus(serving);
  };
  core.setServing(true);
  core.onFatal = [fatalFd](int code) {
    const std::uint64_t value = static_cast<std::uint64_t>(code);
    [[maybe_unused]] const ssize_t n = ::write(fatalFd, &value, sizeof value);
  };

  const std::shared_ptr<Engine> engine = core.engine();
  const DeviceInfo* device = engine->device();
  const std::string limits =
      "{\"max_message_bytes\":" + std::to_string(options.maxMessageBytes) +
      ",\"max_queue_bytes\":" + std::to_string(options.maxQueueBytes) +
      ",\"max_batch_delay_us\":" + std::to_string(options.maxBatchDelayUs) +
      ",\"drain_timeout_ms\":" + std::to_string(options.drainTimeout.count()) +
      ",\"max_regions\":" + std::to_string(options.maxRegions) + "}";
  log.write(LogLine("start")
                .add("listen", RawJson{jsonList(bound)})
                .add("backend", toString(engine->backend()))
                .add("device", device ? device->name : std::string("none"))
                .add("description", engine->describe())
                .add("tls", RawJson{tls ? "true" : "false"})
                .add("limits", RawJson{limits})
                .add("metrics", options.metricsListen)
                .add("pid", static_cast<long long>(::getpid())));

  // Wait for a signal or a fatal error.
  int exitCode = 0;
  std::string reason;
  for (;;) {
    pollfd fds[2] = {{signalFd, POLLIN, 0}, {fatalFd, POLLIN, 0}};
    if (::poll(fds, 2, -1) < 0) {
      if (errno == EINTR) continue;
      break;
    }
    if (fds[0].revents & POLLIN) {
      signalfd_siginfo info{};
      [[maybe_unused]] const ssize_t n = ::read(signalFd, &info, sizeof info);
      reason = info.ssi_signo == SIGINT ? "SIGINT" : "SIGTERM";
      break;
    }
    if (fds[1].revents & POLLIN) {
      std::uint64_t value = 0;
      [[maybe_unused]] const ssize_t n = ::read(fatalFd, &value, sizeof value);
      exitCode = static_cast<int>(value);
      reason = "device lost and not recreated";
      break;
    }
  }

  // Drain: NOT_SERVING, new calls refused, accepted ones finished within --drain-timeout.
  const auto drainStart = std::chrono::steady_clock::now();
  core.beginDrain();
  const long long callsAtSignal = core.tracker().beforeDrainActive();
  const long long queuedAtSignal = core.inFlight.load();
  const auto deadline = drainStart + options.drainTimeout;
  while ((core.inFlight.load() > 0 || core.tracker().beforeDrainActive() > 0) &&
         std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  const std::size_t refusedQueued = core.pool().refuseQueued();
  // Calls already running on the engine cannot be interrupted: they finish.
  while (core.inFlight.load() > 0) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  // Calls begun during the drain are being refused (UNAVAILABLE): let those in progress get
  // their answer rather than be cancelled by the shutdown.
  const auto grace = std::max(deadline, std::chrono::steady_clock::now() + std::chrono::milliseconds(200));
  // ... and wait for a quiet moment (no call begun for 50 ms), so that clients told UNAVAILABLE
  // are not sent CANCELLED by the shutdown for a call they had just started.
  const auto quiet = std::chrono::milliseconds(50);
  while ((core.tracker().active() > 0 || std::chrono::steady_clock::now() - core.tracker().lastBegan() < quiet) &&
         std::chrono::steady_clock::now() < grace) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  const long long callsAtShutdown = core.tracker().active();
  if (health) health->SetServingStatus(false);
  server->Shutdown(std::chrono::system_clock::now() + std::chrono::milliseconds(1000));
  server->Wait();
  core.pool().stop();
  for (const Address& a : addresses) {
    if (a.unix) ::unlink(a.path.c_str());
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - drainStart).count();
  log.write(LogLine("stop")
                .add("reason", reason)
                .add("calls_at_signal", callsAtSignal)
                .add("accepted_at_signal", queuedAtSignal)
                .add("calls_at_shutdown", callsAtShutdown)
                .add("completed", static_cast<long long>(core.completed.load()))
                .add("refused_draining", static_cast<long long>(core.refusedDraining.load()))
                .add("refused_at_drain_timeout", static_cast<long long>(refusedQueued))
                .add("refused_queue_full", static_cast<long long>(core.refusedFull.load()))
                .add("expired_in_queue", static_cast<long long>(core.expiredInQueue.load()))
                .add("cancelled_in_queue", static_cast<long long>(core.cancelledInQueue.load()))
                .add("device_losses", static_cast<long long>(core.deviceLosses.load()))
                .add("drain_seconds", RawJson{std::to_string(seconds)})
                .add("exit_code", static_cast<long long>(exitCode)));
  ::close(signalFd);
  ::close(fatalFd);
  return exitCode;
}

}  // namespace vkrot::service
