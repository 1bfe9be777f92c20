// `vkrot serve`: builds the gRPC server (RotationService, grpc.health.v1, reflection) on the
// listen addresses, writes the start line, waits for SIGTERM/SIGINT (or a fatal device error),
// drains and writes the stop line.
#pragma once

#include "serve_options.hpp"

namespace vkrot::service {

// Runs the server until a signal; returns the process's exit code (0 after a drain, non-zero
// when the device was lost and could not be recreated). Throws vkrot::Error for a bad option
// (Kind::InvalidArgument: a non-loopback address without TLS or --insecure, ...) or a device
// that cannot be used at start.
int runServer(const ServeOptions& options);

// The listen address of the default Unix socket: $XDG_RUNTIME_DIR/vkrot.sock, else
// /tmp/vkrot-<uid>/vkrot.sock (the directory made 0700).
std::string defaultListenAddress();

}  // namespace vkrot::service
