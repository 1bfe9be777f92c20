#include "serve.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <chrono>
#include <cstdlib>

#include "flags.hpp"
#include "server.hpp"

namespace vkrot::cli {
namespace {

constexpr const char* kServeFooter =
    "The service: gRPC (proto/vkrot/v1/rotation.proto, package vkrot.v1) with\n"
    "grpc.health.v1.Health and server reflection, on every --listen address (default: the Unix\n"
    "socket $XDG_RUNTIME_DIR/vkrot.sock, mode 0600). Every request runs on one shared engine;\n"
    "concurrent small calls are batched by it. A TCP address that is not loopback needs\n"
    "--tls-cert/--tls-key, or --insecure. With --log-format json, one JSON line at start\n"
    "(the bound addresses, backend, device, limits) and one at stop (the calls completed and\n"
    "refused). SIGTERM or SIGINT: health NOT_SERVING, new calls UNAVAILABLE, accepted calls\n"
    "finish within --drain-timeout (those not started by then get UNAVAILABLE), exit 0.\n"
    "A lost device: its calls UNAVAILABLE, health NOT_SERVING until the engine is recreated;\n"
    "exit 4 if it cannot be.\n\n";

// "10s", "500ms", "1.5" (seconds).
std::chrono::milliseconds parseDuration(const std::string& flag, const std::string& text) {
  std::string number = text;
  double scale = 1000;
  if (number.ends_with("ms")) {
    number.resize(number.size() - 2);
    scale = 1;
  } else if (number.ends_with("s")) {
    number.resize(number.size() - 1);
  }
  char* end = nullptr;
  const double value = std::strtod(number.c_str(), &end);
  if (number.empty() || *end != '\0' || !std::isfinite(value) || value < 0) {
    throw UsageError(flag + ": '" + text + "' is not a duration (e.g. 10s, 500ms)");
  }
  return std::chrono::milliseconds(static_cast<long long>(std::llround(value * scale)));
}

}  // namespace

void addServe(CLI::App& app, ServeCommand& c) {
  service::ServeOptions& o = c.options;
  CLI::App& cmd = *(c.app = app.add_subcommand("serve", "Run the rotation service (gRPC)"));
  cmd.add_option("--listen", o.listen,
                 "address to serve: unix:PATH or host:port (port 0: a free one); repeatable "
                 "(default unix:$XDG_RUNTIME_DIR/vkrot.sock)")
      ->type_name("ADDR");
  cmd.add_option("--max-message-bytes", o.maxMessageBytes,
                 "largest unary request (default 16 MiB, which admits an OS1-128 frame); larger "
                 "ones get RESOURCE_EXHAUSTED: use the streaming RPCs")
      ->type_name("BYTES")->capture_default_str();
  cmd.add_option("--max-queue-bytes", o.maxQueueBytes,
                 "bytes of requests queued or running at once; beyond: RESOURCE_EXHAUSTED at once")
      ->type_name("BYTES")->capture_default_str();
  cmd.add_option("--max-pending-bytes", o.maxPendingBytes,
                 "hard cap on the bytes held by unary messages and stream chunks not yet admitted "
                 "(being received; each charged twice gRPC's limit, 4 x --max-message-bytes + 1 MiB, "
                 "while read): calls and streams beyond get RESOURCE_EXHAUSTED at once (0: none)")
      ->type_name("BYTES")->capture_default_str();
  cmd.add_option("--max-batch-delay-us", o.maxBatchDelayUs,
                 "how long a call waits for others to batch with it (microseconds)")
      ->type_name("US")->capture_default_str();
  cmd.add_option("--drain-timeout", c.drainTimeout,
                 "on SIGTERM/SIGINT, how long accepted calls may take to finish")
      ->type_name("DURATION")->capture_default_str();
  cmd.add_option("--tls-cert", o.tlsCert, "PEM certificate chain for TCP addresses")->type_name("FILE");
  cmd.add_option("--tls-key", o.tlsKey, "PEM private key of --tls-cert")->type_name("FILE");
  cmd.add_option("--tls-client-ca", o.tlsClientCa,
                 "PEM CA bundle: require client certificates signed by it (mutual TLS)")
      ->type_name("FILE");
  cmd.add_flag("--insecure", o.insecure, "allow a non-loopback TCP address without TLS (a warning is logged)");
  cmd.add_option("--metrics-listen", o.metricsListen, "host:port for Prometheus metrics over HTTP")
      ->type_name("ADDR");
  cmd.add_option("--log-format", o.logFormat, "text or json")->type_name("text|json")->capture_default_str();
  cmd.add_option("--backend", c.backend,
                 "vulkan, cpu, cpu-fast or auto (a hardware GPU when there is one, else cpu-fast)")
      ->type_name("vulkan|cpu|cpu-fast|auto")->capture_default_str();
  cmd.add_option("--device", o.device, "Vulkan device: an index from 'vkrot devices' or a name substring")
      ->type_name("SELECTOR");
  cmd.add_option("--max-regions", o.maxRegions, "shared-memory regions registered at once")
      ->type_name("N")->capture_default_str();
  cmd.add_option("--workers", o.workers, "threads running engine calls")->type_name("N")->capture_default_str();
  cmd.add_option("--test-call-delay-ms", c.testDelayMs, "testing: each call waits this long first")
      ->group("");  // hidden
  cmd.add_flag("--test-fail-recreate", o.testFailRecreate, "testing: recreating the engine fails")->group("");
  cmd.footer(kServeFooter);
}

int runServe(ServeCommand& c) {
  c.options.backend = parseBackend(c.backend);
  c.options.drainTimeout = parseDuration("--drain-timeout", c.drainTimeout);
  c.options.testCallDelay = std::chrono::milliseconds(c.testDelayMs);
  return service::runServer(c.options);
}

}  // namespace vkrot::cli
