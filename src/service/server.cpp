#include "server.hpp"

#include <malloc.h>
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

#include <absl/synchronization/mutex.h>
#include <grpc/grpc.h>
#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/grpcpp.h>
#include <grpcpp/health_check_service_interface.h>

#include "log.hpp"
#include "rotation_service.hpp"
#include "service/listen_address.hpp"
#include "service/unix_listener.hpp"
#include "vkrot/error.hpp"

namespace vkrot::service {
namespace {

[[noreturn]] void badOption(const std::string& message) {
  throw Error(Error::Kind::InvalidArgument, message);
}

std::string readPem(const std::string& path, const char* flag) {
  std::ifstream in(path, std::ios::binary);
  if (!in) badOption(std::string(flag) + " " + path + ": cannot be read");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string jsonList(const std::vector<std::string>& items) {
  std::string out = "[";
  for (std::size_t i = 0; i < items.size(); ++i) out += (i ? "," : "") + jsonQuote(items[i]);
  return out + "]";
}

// The flow-control window a call waiting for the PendingGate may fill, and what it is charged
// for it (with its metadata, arena and socket-read slack).
constexpr int kGateWindowBytes = 64 * 1024;
constexpr std::uint64_t kGateWaitBytes = 128 * 1024;

int grpcLimit(std::uint64_t bytes) { return static_cast<int>(grpcMessageLimit(bytes)); }

// A frame's buffers (4 MiB requests, 3 MiB responses, gRPC's read slices) are allocated and
// freed on every call. glibc gives such blocks back to the kernel (mmap/munmap above its mmap
// threshold, MADV_DONTNEED when trimming a thread's arena), so each call page-faults its buffers
// in afresh, which on this machine cost more than the call's compute. Keeping freed memory in
// the process makes the next call reuse it: RSS stays at the working set.
void keepFreedMemory() {
  mallopt(M_MMAP_THRESHOLD, 32 << 20);   // glibc's maximum: blocks up to 32 MiB from the arenas
  mallopt(M_TRIM_THRESHOLD, 256 << 20);  // trim only beyond 256 MiB free at an arena's top
}

// What keepFreedMemory keeps grows slowly under a long mixed load: each of gRPC's and the
// pool's threads has its own arena, and each arena's free memory reaches a new high now and
// then (a 20-minute soak: heap in use flat at 26 MB, the arenas' total rising 2.5 MB in 4
// minutes, RSS +8.5%). Once a minute the server hands the arenas' free pages back
// (malloc_trim): RSS returns to the working set, and a frame's buffers fault in again at most
// once a minute.
constexpr int kTrimIntervalMs = 60 * 1000;

}  // namespace

std::uint64_t grpcMessageLimit(std::uint64_t maxMessageBytes) {
  const std::uint64_t limit = maxMessageBytes * 4 + (1u << 20);
  return std::min<std::uint64_t>(limit, INT_MAX);
}

std::string defaultListenAddress() { return "unix:" + defaultSocketPath(); }

int runServer(const ServeOptions& options) {
  // Signals: blocked in every thread (all start after this), read from a signalfd here.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  // gRPC's own reference, held for the life of the process (taken after the mask, so that its
  // threads inherit it). Without it the last gRPC object destroyed after the stop line runs
  // grpc_shutdown, which joins an executor thread that may sit in a poll of up to 10 s while a
  // client connection is still open: the process then exited up to 10 s after its stop line.
  static const bool grpcHeld = (grpc_init(), true);
  // Debian builds Abseil without NDEBUG, which leaves absl::Mutex's deadlock detection on: every
  // lock of gRPC's mutexes also updated a process-wide lock graph under one spin lock (about 5%
  // of a busy server's samples: GraphCycles, its spin loop, the mutex code around them). The
  // server has no use for it.
  absl::SetMutexDeadlockDetectionMode(absl::OnDeadlockCycle::kIgnore);
  (void)grpcHeld;
  ::signal(SIGPIPE, SIG_IGN);  // a client gone mid-stream is an error return, not the end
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

  std::vector<ListenAddress> addresses;
  for (const std::string& text : options.listen) addresses.push_back(parseListenAddress(text));
  if (addresses.empty()) addresses.push_back(parseListenAddress(defaultListenAddress()));
  for (const ListenAddress& a : addresses) {
    if (a.loopback()) continue;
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

  keepFreedMemory();
  ServiceCore core(options, log);
  core.start();
  RotationServiceImpl service(core);

  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  // Memory held by messages not yet admitted (gRPC reads and assembles a unary message whole
  // before a registered method sees it): under --max-pending-bytes the unary methods that carry
  // points are generic methods read through the PendingGate, a hard cap. A call waiting for
  // the gate holds at most its flow-control window: the server announces a fixed one
  // (kGateWindowBytes; no BDP probing, which would raise it) and charges kGateWaitBytes for it
  // with the call's metadata and arena. A call being read is charged the most a message takes,
  // raw and parsed: twice gRPC's receive limit. The streams read each chunk through the same
  // gate (StreamReads) at the same charge: a chunk, like a unary message, is bounded only by
  // gRPC's receive limit until it is parsed (the service compares it with --max-message-bytes
  // after that; TransformCloud's chunks not at all). Between chunks a stream keeps the charge
  // of its window. (gRPC's own ResourceQuota is soft in 1.51: allocation never fails, and under
  // pressure it closes connections.)
  std::unique_ptr<PendingGate> gate;
  std::unique_ptr<GatedUnaryService> gated;
  if (options.maxPendingBytes != 0) {
    const std::uint64_t readCharge = 2 * grpcMessageLimit(options.maxMessageBytes);
    if (options.maxPendingBytes < readCharge) {
      badOption("--max-pending-bytes " + std::to_string(options.maxPendingBytes) +
                ": less than one message being received, raw and parsed, at gRPC's limit for "
                "--max-message-bytes (2 x (4 x " + std::to_string(options.maxMessageBytes) +
                " + 1 MiB) = " + std::to_string(readCharge) + "); raise it or lower --max-message-bytes");
    }
    gate = std::make_unique<PendingGate>(options.maxPendingBytes, kGateWaitBytes, readCharge);
    gate->observe([&core](std::uint64_t now, std::uint64_t peak) { core.metrics().pendingBytes(now, peak); });
    core.pendingGate = gate.get();
    service.markPointMethodsGeneric();
    gated = std::make_unique<GatedUnaryService>(core, *gate);
    builder.RegisterCallbackGenericService(gated.get());
    builder.AddChannelArgument(GRPC_ARG_HTTP2_BDP_PROBE, 0);
    builder.AddChannelArgument(GRPC_ARG_HTTP2_STREAM_LOOKAHEAD_BYTES, kGateWindowBytes);
  }
  builder.SetMaxReceiveMessageSize(grpcLimit(options.maxMessageBytes));
  builder.SetMaxSendMessageSize(grpcLimit(options.maxMessageBytes));
  builder.RegisterService(&service);
  {
    std::vector<std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface>> interceptors;
    interceptors.push_back(core.tracker().factory());
    builder.experimental().SetInterceptorCreators(std::move(interceptors));
  }
  // Unix sockets: our own accept loop (UnixListener), so each connection's peer credentials
  // are known for the shared-memory path; TCP: gRPC's own ports.
  std::vector<int> ports(addresses.size(), 0);
  std::vector<std::unique_ptr<UnixListener>> listeners;
  for (std::size_t i = 0; i < addresses.size(); ++i) {
    const ListenAddress& a = addresses[i];
    if (a.kind == ListenAddress::Kind::Unix) {
      listeners.push_back(std::make_unique<UnixListener>(a.path));
    } else {
      builder.AddListeningPort(a.grpcTarget(), tcpCredentials, &ports[i]);
    }
  }
  std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  if (!server) throw Error(Error::Kind::Io, "the gRPC server could not be started (an address in use?)");
  for (auto& l : listeners) l->start(*server);
  core.peerOf = [&listeners](std::string_view peer) -> std::optional<PeerIdentity> {
    for (const auto& l : listeners) {
      if (auto id = l->peerOf(peer)) return id;
    }
    return std::nullopt;
  };
  std::vector<std::string> bound;
  for (std::size_t i = 0; i < addresses.size(); ++i) {
    const ListenAddress& a = addresses[i];
    if (a.kind == ListenAddress::Kind::Unix) {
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
      ",\"max_pending_bytes\":" + std::to_string(options.maxPendingBytes) +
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
                .add("metrics", core.metrics().boundAddress())
                .add("pid", static_cast<long long>(::getpid())));

  // Wait for a signal or a fatal error.
  int exitCode = 0;
  std::string reason;
  for (;;) {
    pollfd fds[2] = {{signalFd, POLLIN, 0}, {fatalFd, POLLIN, 0}};
    const int ready = ::poll(fds, 2, kTrimIntervalMs);
    if (ready < 0) {
      if (errno == EINTR) continue;
      break;
    }
    if (ready == 0) {
      malloc_trim(0);
      continue;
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
  core.drainExpired = true;
  const std::size_t refusedQueued = core.pool().refuseQueued();
  // Calls already running on the engine cannot be interrupted: they finish.
  while (core.inFlight.load() > 0) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  // Calls begun during the drain are being refused (UNAVAILABLE): let those in progress get
  // their answer rather than be cancelled by the shutdown.
  const auto grace = std::max(deadline, std::chrono::steady_clock::now() + std::chrono::milliseconds(200));
  // ... and wait for a quiet moment (no call begun or answered for 200 ms), so that clients
  // are not sent CANCELLED by the shutdown for a call they had just started: gRPC 1.51 cancels
  // a call that arrives after Shutdown begins and before the client has seen its GOAWAY
  // (grpc/grpc#41785). A client just answered, on a loaded machine, may take tens of ms to
  // send its next call (50 ms measured from calls begun only still let 13 of 16 through).
  const auto quiet = std::chrono::milliseconds(200);
  while ((core.tracker().active() > 0 || std::chrono::steady_clock::now() - core.tracker().lastActivity() < quiet) &&
         std::chrono::steady_clock::now() < grace) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  const long long callsAtShutdown = core.tracker().active();
  if (health) health->SetServingStatus(false);
  for (auto& l : listeners) l->stop();
  server->Shutdown(std::chrono::system_clock::now() + std::chrono::milliseconds(1000));
  server->Wait();
  core.pool().stop();
  core.peerOf = nullptr;
  listeners.clear();  // unlinks the socket files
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
                .add("refused_pending_full", static_cast<long long>(core.refusedPending.load()))
                .add("pending_bytes", static_cast<long long>(gate ? gate->bytesInUse() : 0))
                .add("pending_peak_bytes", static_cast<long long>(gate ? gate->peakBytes() : 0))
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
