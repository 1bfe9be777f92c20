// The service tests' scrape of a server's metrics (--metrics-listen 127.0.0.1:0): GET /metrics
// over a plain socket, the bound port from the start line, and one sample's value.
#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <limits>
#include <sstream>
#include <string>

namespace vkrot::test {

// GET /metrics on 127.0.0.1:`port`: the body (with the HTTP header in front).
inline std::string scrape(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    ::close(fd);
    return "";
  }
  const std::string get = "GET /metrics HTTP/1.0\r\nHost: localhost\r\n\r\n";
  std::string body;
  if (::write(fd, get.data(), get.size()) == static_cast<ssize_t>(get.size())) {
    timeval tv{5, 0};
    ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    char buffer[4096];
    for (ssize_t k; (k = ::read(fd, buffer, sizeof buffer)) > 0;) body.append(buffer, std::size_t(k));
  }
  ::close(fd);
  return body;
}

// The value of the sample `name` (no labels), NaN when absent.
inline double sample(const std::string& text, const std::string& name) {
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(name + " ", 0) == 0) return std::stod(line.substr(name.size() + 1));
  }
  return std::numeric_limits<double>::quiet_NaN();
}

// The metrics port a start line names ("metrics":"127.0.0.1:PORT"), or 0.
inline int metricsPort(const std::string& startLine) {
  const std::size_t at = startLine.find("\"metrics\":\"127.0.0.1:");
  return at == std::string::npos ? 0 : std::atoi(startLine.c_str() + at + 21);
}

}  // namespace vkrot::test
