#include "service/listen_address.hpp"

#include <arpa/inet.h>
#include <netdb.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>

#include "vkrot/error.hpp"

namespace vkrot::service {
namespace {

[[noreturn]] void fail(std::string_view text, const std::string& why) {
  throw Error(Error::Kind::InvalidArgument,
              "listen address '" + std::string(text) + "': " + why);
}

// sun_path holds the path and its terminating NUL.
constexpr std::size_t kMaxSocketPath = sizeof(sockaddr_un{}.sun_path) - 1;

bool isLoopback(const sockaddr* address) {
  if (address->sa_family == AF_INET) {
    const auto* v4 = reinterpret_cast<const sockaddr_in*>(address);
    return (ntohl(v4->sin_addr.s_addr) >> 24) == 127;
  }
  if (address->sa_family == AF_INET6) {
    const auto* v6 = reinterpret_cast<const sockaddr_in6*>(address);
    if (IN6_IS_ADDR_LOOPBACK(&v6->sin6_addr)) return true;
    return IN6_IS_ADDR_V4MAPPED(&v6->sin6_addr) && v6->sin6_addr.s6_addr[12] == 127;
  }
  return false;
}

}  // namespace

bool ListenAddress::loopback() const {
  if (kind == Kind::Unix) return true;
  std::string name = host;
  if (name.size() >= 2 && name.front() == '[' && name.back() == ']') {
    name = name.substr(1, name.size() - 2);
  }
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* found = nullptr;
  if (getaddrinfo(name.c_str(), nullptr, &hints, &found) != 0 || found == nullptr) return false;
  bool all = true;
  for (const addrinfo* a = found; a != nullptr; a = a->ai_next) {
    all = all && isLoopback(a->ai_addr);
  }
  freeaddrinfo(found);
  return all;
}

std::string ListenAddress::grpcTarget() const {
  if (kind == Kind::Unix) return "unix:" + path;
  return host + ":" + std::to_string(port);
}

ListenAddress parseListenAddress(std::string_view text) {
  ListenAddress out;
  out.text = std::string(text);
  if (text.starts_with("unix:")) {
    std::string_view path = text.substr(5);
    if (path.starts_with("//")) {
      path.remove_prefix(2);  // unix:///abs/path, the URI form gRPC also takes
      if (!path.starts_with("/")) fail(text, "unix:// takes an absolute path (unix:///run/x.sock)");
    }
    if (path.empty()) fail(text, "the socket path is empty (unix:PATH)");
    if (path.find('\0') != std::string_view::npos) fail(text, "the path contains a NUL byte");
    if (path.size() > kMaxSocketPath) {
      fail(text, "the socket path is " + std::to_string(path.size()) + " bytes; at most " +
                     std::to_string(kMaxSocketPath) + " fit in a Unix socket address");
    }
    out.kind = ListenAddress::Kind::Unix;
    out.path = std::string(path);
    return out;
  }
  if (const auto scheme = text.find("://"); scheme != std::string_view::npos) {
    fail(text, "unknown scheme '" + std::string(text.substr(0, scheme)) +
                   "://'; give unix:PATH or host:port");
  }
  if (text.starts_with("unix-abstract:") || text.starts_with("dns:") ||
      text.starts_with("ipv4:") || text.starts_with("ipv6:") || text.starts_with("vsock:")) {
    fail(text, "unknown scheme; give unix:PATH or host:port");
  }
  out.kind = ListenAddress::Kind::Tcp;
  std::string_view portText;
  if (text.starts_with("[")) {
    const auto close = text.find(']');
    if (close == std::string_view::npos) fail(text, "an IPv6 address without its closing ']'");
    out.host = std::string(text.substr(0, close + 1));
    if (close == 1) fail(text, "the host is empty");
    if (close + 1 >= text.size() || text[close + 1] != ':') {
      fail(text, "the port is missing ([v6]:port)");
    }
    portText = text.substr(close + 2);
    in6_addr parsed{};
    if (inet_pton(AF_INET6, out.host.substr(1, out.host.size() - 2).c_str(), &parsed) != 1) {
      fail(text, "'" + out.host + "' is not an IPv6 address");
    }
  } else {
    const auto colon = text.rfind(':');
    if (colon == std::string_view::npos) fail(text, "the port is missing (host:port or unix:PATH)");
    out.host = std::string(text.substr(0, colon));
    portText = text.substr(colon + 1);
    if (out.host.empty()) fail(text, "the host is empty (127.0.0.1:PORT, or 0.0.0.0:PORT for all)");
    if (out.host.find(':') != std::string::npos) {
      fail(text, "an IPv6 address goes in brackets: [" + out.host + "]:" + std::string(portText));
    }
    if (out.host.find_first_of("/[] \t") != std::string::npos) {
      fail(text, "'" + out.host + "' is not a host name or address");
    }
  }
  if (portText.empty()) fail(text, "the port is missing");
  if (portText.size() > 5 || portText.find_first_not_of("0123456789") != std::string_view::npos) {
    fail(text, "the port '" + std::string(portText) + "' is not a number from 0 to 65535");
  }
  const int port = std::atoi(std::string(portText).c_str());
  if (port > 65535) fail(text, "the port " + std::to_string(port) + " is above 65535");
  out.port = port;
  return out;
}

std::string defaultSocketPath() {
  if (const char* runtime = std::getenv("XDG_RUNTIME_DIR"); runtime != nullptr && *runtime != 0) {
    return std::string(runtime) + "/vkrot.sock";
  }
  const uid_t uid = getuid();
  const std::string dir = "/tmp/vkrot-" + std::to_string(uid);
  if (mkdir(dir.c_str(), 0700) != 0 && errno != EEXIST) {
    throw Error(Error::Kind::Io, "cannot create " + dir + ": " + std::strerror(errno));
  }
  struct stat st {};
  if (lstat(dir.c_str(), &st) != 0) {
    throw Error(Error::Kind::Io, "cannot inspect " + dir + ": " + std::strerror(errno));
  }
  if (!S_ISDIR(st.st_mode)) {
    throw Error(Error::Kind::InvalidArgument, dir + " exists and is not a directory");
  }
  if (st.st_uid != uid) {
    throw Error(Error::Kind::InvalidArgument,
                dir + " belongs to uid " + std::to_string(st.st_uid) + ", not to this user (" +
                    std::to_string(uid) + "); give --listen unix:PATH or set XDG_RUNTIME_DIR");
  }
  if ((st.st_mode & 077) != 0) {
    throw Error(Error::Kind::InvalidArgument,
                dir + " is open to group or others (mode 0" +
                    std::to_string((st.st_mode >> 6) & 7) + std::to_string((st.st_mode >> 3) & 7) +
                    std::to_string(st.st_mode & 7) + "); chmod 700 it");
  }
  return dir + "/vkrot.sock";
}

}  // namespace vkrot::service
