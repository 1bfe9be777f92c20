#include "service/unix_listener.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <grpcpp/server.h>
#include <grpcpp/server_posix.h>

#include <cerrno>
#include <charconv>
#include <chrono>
#include <cstring>
#include <mutex>
#include <thread>
#include <unordered_map>

#include "vkrot/error.hpp"

namespace vkrot::service {
namespace {

[[noreturn]] void failErrno(const std::string& what) {
  throw Error(Error::Kind::Io, what + ": " + std::strerror(errno));
}

sockaddr_un socketAddress(const std::string& path) {
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  if (path.empty() || path.size() >= sizeof(address.sun_path)) {
    throw Error(Error::Kind::InvalidArgument,
                "Unix socket path '" + path + "' is " + std::to_string(path.size()) +
                    " bytes; it must be 1 to " + std::to_string(sizeof(address.sun_path) - 1));
  }
  std::memcpy(address.sun_path, path.c_str(), path.size() + 1);
  return address;
}

// Whether a server listens on the socket file at `path`. Non-blocking, so that a live server
// whose backlog is full (connect() would wait) counts as live at once (EAGAIN).
bool answers(const sockaddr_un& address) {
  const int probe = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (probe < 0) failErrno("socket(AF_UNIX)");
  const int rc = connect(probe, reinterpret_cast<const sockaddr*>(&address), sizeof(address));
  const int error = errno;
  close(probe);
  if (rc == 0 || error == EAGAIN || error == EINPROGRESS) return true;
  if (error == ECONNREFUSED || error == ENOENT) return false;
  errno = error;
  failErrno(std::string("connecting to the existing socket ") + address.sun_path);
}

}  // namespace

struct UnixListener::State {
  std::string path;
  int listenFd = -1;
  int wakeFd = -1;  // an eventfd: stop() wakes the accept thread with it
  std::thread thread;
  std::mutex stopMutex;
  bool stopped = false;
  std::atomic<std::uint64_t> accepted{0};
  mutable std::mutex peersMutex;
  // Keyed by fd number: an entry is replaced when the number comes back from accept(); gRPC
  // keeps a connection's fd open as long as calls on it run, so a live call's entry is its own.
  std::unordered_map<int, PeerIdentity> peers;

  void acceptLoop(grpc::Server* server);
  void closeFds() {
    if (listenFd >= 0) close(listenFd);
    if (wakeFd >= 0) close(wakeFd);
    listenFd = wakeFd = -1;
  }
};

UnixListener::UnixListener(std::string path) : state_(std::make_unique<State>()) {
  state_->path = std::move(path);
  const std::string& p = state_->path;
  const sockaddr_un address = socketAddress(p);

  struct stat st {};
  if (lstat(p.c_str(), &st) == 0) {
    if (!S_ISSOCK(st.st_mode)) {
      throw Error(Error::Kind::InvalidArgument,
                  "'" + p + "' exists and is not a socket; not replacing it");
    }
    if (answers(address)) {
      throw Error(Error::Kind::InvalidArgument,
                  "another server is listening on '" + p + "'; stop it or choose another path");
    }
    if (unlink(p.c_str()) != 0 && errno != ENOENT) failErrno("removing the stale socket " + p);
  } else if (errno != ENOENT) {
    failErrno("inspecting " + p);
  }

  try {
    state_->listenFd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
    if (state_->listenFd < 0) failErrno("socket(AF_UNIX)");
    if (bind(state_->listenFd, reinterpret_cast<const sockaddr*>(&address), sizeof(address)) != 0) {
      failErrno("binding the Unix socket " + p);
    }
    // Before listen(): until then a connect() is refused, so no one gets in under the umask's mode.
    if (chmod(p.c_str(), 0600) != 0) {
      const int error = errno;
      unlink(p.c_str());
      errno = error;
      failErrno("chmod 0600 " + p);
    }
    if (listen(state_->listenFd, SOMAXCONN) != 0) {
      const int error = errno;
      unlink(p.c_str());
      errno = error;
      failErrno("listen on " + p);
    }
    state_->wakeFd = eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
    if (state_->wakeFd < 0) {
      unlink(p.c_str());
      failErrno("eventfd");
    }
  } catch (...) {
    state_->closeFds();
    throw;
  }
}

UnixListener::~UnixListener() {
  stop();
  state_->closeFds();
  unlink(state_->path.c_str());
}

void UnixListener::start(grpc::Server& server) {
  std::lock_guard lock(state_->stopMutex);
  if (state_->stopped || state_->thread.joinable()) {
    throw Error(Error::Kind::InvalidArgument, "UnixListener::start: already started or stopped");
  }
  State* state = state_.get();
  state_->thread = std::thread([state, &server] { state->acceptLoop(&server); });
}

void UnixListener::stop() {
  std::lock_guard lock(state_->stopMutex);
  if (state_->stopped) return;
  state_->stopped = true;
  if (state_->thread.joinable()) {
    const std::uint64_t one = 1;
    while (write(state_->wakeFd, &one, sizeof(one)) < 0 && errno == EINTR) {
    }
    state_->thread.join();
  }
  // Refuse new connections now (and reset those still in the backlog) instead of leaving them
  // to wait for an accept that will not come; the file stays until destruction.
  if (state_->listenFd >= 0) {
    close(state_->listenFd);
    state_->listenFd = -1;
  }
}

void UnixListener::State::acceptLoop(grpc::Server* server) {
  pollfd fds[2] = {{listenFd, POLLIN, 0}, {wakeFd, POLLIN, 0}};
  for (;;) {
    fds[0].revents = fds[1].revents = 0;
    if (poll(fds, 2, -1) < 0) {
      if (errno == EINTR) continue;
      return;  // not expected with valid fds; the listener then just stops accepting
    }
    if (fds[1].revents != 0) return;
    if ((fds[0].revents & POLLIN) == 0) continue;
    for (;;) {
      const int fd = accept4(listenFd, nullptr, nullptr, SOCK_CLOEXEC | SOCK_NONBLOCK);
      if (fd < 0) {
        if (errno == EINTR || errno == ECONNABORTED) continue;
        if (errno == EMFILE || errno == ENFILE || errno == ENOBUFS || errno == ENOMEM) {
          // Out of descriptors: leave the connection in the backlog and retry shortly rather
          // than spin; the peer sees a slow connect, the server stays up.
          std::this_thread::sleep_for(std::chrono::milliseconds(20));
        }
        break;  // EAGAIN: the backlog is empty
      }
      ucred credentials{};
      socklen_t length = sizeof(credentials);
      if (getsockopt(fd, SOL_SOCKET, SO_PEERCRED, &credentials, &length) != 0) {
        close(fd);
        continue;
      }
      {
        std::lock_guard lock(peersMutex);
        peers[fd] = PeerIdentity{credentials.pid, credentials.uid, credentials.gid};
      }
      accepted.fetch_add(1, std::memory_order_relaxed);
      grpc::AddInsecureChannelFromFd(server, fd);  // gRPC owns and closes the fd from here
    }
  }
}

std::optional<PeerIdentity> UnixListener::peerOf(std::string_view peer) const {
  constexpr std::string_view kPrefix = "fd:";
  if (!peer.starts_with(kPrefix)) return std::nullopt;
  const std::string_view digits = peer.substr(kPrefix.size());
  int fd = -1;
  const auto [end, error] = std::from_chars(digits.data(), digits.data() + digits.size(), fd);
  if (error != std::errc{} || end != digits.data() + digits.size() || fd < 0) return std::nullopt;
  std::lock_guard lock(state_->peersMutex);
  const auto found = state_->peers.find(fd);
  if (found == state_->peers.end()) return std::nullopt;
  return found->second;
}

std::uint64_t UnixListener::connectionsAccepted() const {
  return state_->accepted.load(std::memory_order_relaxed);
}

const std::string& UnixListener::path() const { return state_->path; }

}  // namespace vkrot::service
