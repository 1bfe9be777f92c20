// The service's Prometheus metrics, served over HTTP (prometheus-cpp's pull Exposer) on
// `--metrics-listen`, GET /metrics, text exposition format 0.0.4.
//
//   vkrot_requests_total{method,code}               counter: finished RPCs by method and status
//                                                   (code: the status's name, "OK", "CANCELLED", ...)
//   vkrot_request_duration_seconds{stage}           histogram: stage="queue" | "compute"
//   vkrot_queue_depth_requests, vkrot_queue_depth_bytes     gauges: queued or running now
//   vkrot_batch_size                                histogram: small calls the engine ran together
//                                                   (one batch, one submit; Vulkan backend only)
//   vkrot_points_processed_total                    counter
//   vkrot_device_submits_total, vkrot_engine_calls_total, vkrot_engine_queue_waits_total,
//   vkrot_engine_bytes_in_total, vkrot_engine_bytes_out_total   counters (EngineStats)
//   vkrot_staging_bytes, vkrot_staging_peak_bytes   gauges (EngineStats)
//   vkrot_pending_bytes, vkrot_pending_peak_bytes   gauges: what --max-pending-bytes charges now
//                                                   for messages being received, and its most
//                                                   (PendingGate; 0 without the flag)
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>

#include "vkrot/engine.hpp"

namespace vkrot::service {

// Thread-safe: every method may be called from any thread.
class Metrics {
 public:
  // Serves GET /metrics on `listen`, "host:port" with an IPv4 or "localhost" host (port 0: a
  // free one), or nothing over HTTP for "". Throws vkrot::Error(InvalidArgument) naming the
  // address when it cannot be parsed or bound, or is IPv6 (Debian's civetweb has no IPv6).
  explicit Metrics(const std::string& listen);
  ~Metrics();
  Metrics(const Metrics&) = delete;
  Metrics& operator=(const Metrics&) = delete;

  // "127.0.0.1:40124" with the real bound port ("localhost" given as 127.0.0.1), "" when no HTTP.
  std::string boundAddress() const;

  // One finished RPC: `method` ("Rotate", "DeskewStream", ...), its gRPC status code (0 = OK),
  // and the seconds it spent queued and computing, each observed in the duration histogram
  // unless negative (a call refused before it queued, or that never ran: pass -1).
  void requestFinished(std::string_view method, int grpcCode, double queueSeconds,
                       double computeSeconds);
  // Points (or quaternions, or elements) processed.
  void pointsProcessed(std::uint64_t n);
  // One batch ran: `calls` requests together.
  void batchSize(std::size_t calls);
  // The admission queue now: requests and bytes queued or running.
  void queueDepth(std::int64_t requests, std::int64_t bytes);
  // The PendingGate's charge now and the most it has been.
  void pendingBytes(std::uint64_t now, std::uint64_t peak);
  // The engine's counters, read at each scrape (called on the HTTP thread; it must not block
  // for long). Replaces any earlier source; an empty function removes it.
  void setEngineStats(std::function<vkrot::EngineStats()> source);

  // The exposition text a scrape would return now (what GET /metrics serves).
  std::string text() const;

 private:
  struct State;
  std::shared_ptr<State> state_;
};

}  // namespace vkrot::service
