// Addresses given with `vkrot serve --listen ADDR` (and to clients): "unix:PATH" or "host:port".
#pragma once

#include <string>
#include <string_view>

namespace vkrot::service {

// One parsed listen address.
struct ListenAddress {
  enum class Kind { Unix, Tcp };
  Kind kind = Kind::Unix;
  std::string path;  // Unix: the socket's path, as given
  std::string host;  // Tcp: as given ("127.0.0.1", "[::1]", "localhost", "0.0.0.0")
  int port = 0;      // Tcp: 0..65535; 0 = the system picks a free one
  std::string text;  // the address as given on the command line

  // True for a Unix socket, or a Tcp host whose every address (getaddrinfo) is a loopback one
  // (127.0.0.0/8, ::1, ::ffff:127.0.0.0/104). A host that does not resolve, or an unspecified
  // one (0.0.0.0, [::]), is not loopback.
  bool loopback() const;
  // What grpc::ServerBuilder::AddListeningPort and grpc::CreateChannel take: "unix:PATH" or
  // "host:port" (brackets kept around an IPv6 host).
  std::string grpcTarget() const;
};

// Parses "unix:PATH" (also "unix://ABSOLUTE-PATH"), "host:port" or "[v6]:port". Throws
// vkrot::Error(InvalidArgument) naming the address and what is wrong: an empty path or host, a
// path longer than a Unix socket address holds (107 bytes), a missing or non-numeric port or one
// above 65535, an IPv6 address without brackets, an unknown scheme ("tcp://", "dns:").
ListenAddress parseListenAddress(std::string_view text);

// The default Unix socket: $XDG_RUNTIME_DIR/vkrot.sock when the variable is set and not empty,
// else /tmp/vkrot-<uid>/vkrot.sock. In the latter case the directory is created with mode 0700
// if missing; one that is not a directory, is owned by another user or is open to group or
// others is refused (vkrot::Error(InvalidArgument) naming it), as another user could then
// replace the socket.
std::string defaultSocketPath();

}  // namespace vkrot::service
