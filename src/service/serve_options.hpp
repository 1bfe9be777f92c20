// The settings of `vkrot serve`: one field per command-line flag (src/cli/serve.cpp).
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "vkrot/engine.hpp"

namespace vkrot::service {

// Every flag of `vkrot serve`, with its default.
struct ServeOptions {
  std::vector<std::string> listen;  // "unix:PATH" or "host:port"; empty: the default socket
  // Largest unary request or response (default 16 MiB: an OS1-128 frame of 4,194,304 B plus
  // its times and overhead). Larger unary requests get RESOURCE_EXHAUSTED naming the flag.
  std::uint64_t maxMessageBytes = std::uint64_t(16) << 20;
  std::uint64_t maxQueueBytes = std::uint64_t(256) << 20;  // bytes queued or running at once
  // A hard cap on the bytes held by unary messages and stream chunks not yet admitted
  // (PendingGate; server.cpp): calls and streams that would pass it get RESOURCE_EXHAUSTED
  // naming the flag. At least twice gRPC's
  // receive limit (grpcMessageLimit). 0 (the default): none.
  std::uint64_t maxPendingBytes = 0;
  std::uint64_t maxBatchDelayUs = 0;                       // EngineOptions::maxBatchDelay
  std::chrono::milliseconds drainTimeout{10000};
  std::string tlsCert, tlsKey, tlsClientCa;  // PEM files
  bool insecure = false;                     // allow non-loopback TCP without TLS
  std::string metricsListen;                 // "host:port" for Prometheus; empty: none
  std::string logFormat = "text";            // "text" or "json"
  Backend backend = Backend::Auto;
  std::string device;
  std::size_t maxRegions = 64;
  // Threads that run engine calls (each blocks in one call; concurrent small calls reach the
  // engine together so that it batches them).
  unsigned workers = 64;
  // Testing knob (--test-call-delay-ms, hidden): each admitted call waits this long on its
  // worker before its engine work, so that tests can fill the queue deterministically.
  std::chrono::milliseconds testCallDelay{0};
  // Testing knob (--test-fail-recreate, hidden): recreating the engine after a device loss
  // fails, as when the device is gone for good.
  bool testFailRecreate = false;
};

// gRPC's receive limit for --max-message-bytes `bytes`: four times it plus 1 MiB, so that the
// service's own check (whose message names the flag) sees every request up to four times the
// limit. Capped at INT_MAX.
std::uint64_t grpcMessageLimit(std::uint64_t maxMessageBytes);

}  // namespace vkrot::service
