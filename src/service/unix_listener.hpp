// The Unix socket of `vkrot serve`, served by our own accept loop so that each connection's peer
// credentials (SO_PEERCRED) are known: every accepted fd is handed to gRPC with
// grpc::AddInsecureChannelFromFd, and the calls on it name that fd in their peer string.
#pragma once

#include <sys/types.h>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

namespace grpc {
class Server;
}

namespace vkrot::service {

// Who is at the other end of a Unix socket connection, as the kernel recorded it at connect().
struct PeerIdentity {
  pid_t pid = 0;
  uid_t uid = 0;
  gid_t gid = 0;
};

// Listens on a Unix socket and hands each accepted connection to a running grpc::Server.
// Thread-safe: peerOf and connectionsAccepted may be called from any thread at any time.
class UnixListener {
 public:
  // Binds and listens on `path`, mode 0600 (set before listen(), so no one connects earlier).
  // A stale socket file (nothing answers on it) is replaced; a live one (some server accepts on
  // it), or a path that exists and is not a socket, is an error naming the path. Throws
  // vkrot::Error(InvalidArgument) for these and for a path too long for a socket address, and
  // vkrot::Error(Io) when a system call fails (with its errno text).
  explicit UnixListener(std::string path);
  ~UnixListener();  // stop(), then closes the socket and unlinks its file
  UnixListener(const UnixListener&) = delete;
  UnixListener& operator=(const UnixListener&) = delete;

  // Starts the accept thread; `server` must already be started (BuildAndStart) and must outlive
  // stop(). Connections that arrive before start() wait in the listen backlog. Call once.
  void start(grpc::Server& server);
  // Stops accepting (for the drain; call it before grpc::Server::Shutdown): joins the accept
  // thread and closes the listening socket, so new connections are refused at once (the file
  // stays until destruction). Connections already handed to gRPC stay until the server shuts
  // them down. Idempotent; safe without start().
  void stop();

  // The credentials of the connection that `peer` (grpc::ServerContextBase::peer() of a call)
  // came in on: `peer` is "fd:<n>" for connections from this listener (gRPC 1.51's name for a
  // channel made from an fd). nullopt for any other peer ("ipv4:...", "ipv6:...", "unix:...")
  // or an fd this listener did not accept.
  std::optional<PeerIdentity> peerOf(std::string_view peer) const;
  // Connections accepted and handed to gRPC so far.
  std::uint64_t connectionsAccepted() const;
  // The socket's path, as given.
  const std::string& path() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace vkrot::service
