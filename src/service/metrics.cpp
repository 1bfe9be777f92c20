#include "service/metrics.hpp"

#include <prometheus/collectable.h>
#include <prometheus/counter.h>
#include <prometheus/exposer.h>
#include <prometheus/family.h>
#include <prometheus/gauge.h>
#include <prometheus/histogram.h>
#include <prometheus/metric_family.h>
#include <prometheus/registry.h>
#include <prometheus/text_serializer.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <chrono>
#include <thread>
#include <exception>
#include <mutex>
#include <vector>

#include "service/listen_address.hpp"
#include "vkrot/error.hpp"

namespace vkrot::service {
namespace {

// grpc::StatusCode's names, by value (as grpc_status_code_to_string spells them).
constexpr std::array<const char*, 17> kCodeNames = {
    "OK",           "CANCELLED",         "UNKNOWN",          "INVALID_ARGUMENT",
    "DEADLINE_EXCEEDED", "NOT_FOUND",    "ALREADY_EXISTS",   "PERMISSION_DENIED",
    "RESOURCE_EXHAUSTED", "FAILED_PRECONDITION", "ABORTED",  "OUT_OF_RANGE",
    "UNIMPLEMENTED", "INTERNAL",         "UNAVAILABLE",      "DATA_LOSS",
    "UNAUTHENTICATED"};

std::string codeName(int code) {
  if (code >= 0 && code < static_cast<int>(kCodeNames.size())) return kCodeNames[code];
  return std::to_string(code);
}

// 10 us .. ~21 s, doubling: queue waits on an idle server to a long drain.
prometheus::Histogram::BucketBoundaries durationBuckets() {
  prometheus::Histogram::BucketBoundaries out;
  for (double b = 1e-5; b < 30; b *= 2) out.push_back(b);
  return out;
}

// 1 .. 1024 requests per batch.
prometheus::Histogram::BucketBoundaries batchBuckets() {
  prometheus::Histogram::BucketBoundaries out;
  for (double b = 1; b <= 1024; b *= 2) out.push_back(b);
  return out;
}

prometheus::MetricFamily oneValue(const std::string& name, const std::string& help,
                                  prometheus::MetricType type, double value) {
  prometheus::MetricFamily family;
  family.name = name;
  family.help = help;
  family.type = type;
  prometheus::ClientMetric metric;
  if (type == prometheus::MetricType::Counter) {
    metric.counter.value = value;
  } else {
    metric.gauge.value = value;
  }
  family.metric.push_back(metric);
  return family;
}

// The engine's counters, read from the source at each scrape.
class EngineCollectable : public prometheus::Collectable {
 public:
  void set(std::function<vkrot::EngineStats()> source) {
    std::lock_guard lock(mutex_);
    source_ = std::move(source);
  }
  std::vector<prometheus::MetricFamily> Collect() const override {
    std::function<vkrot::EngineStats()> source;
    {
      std::lock_guard lock(mutex_);
      source = source_;
    }
    if (!source) return {};
    vkrot::EngineStats s;
    try {
      s = source();
    } catch (const std::exception&) {
      return {};  // an engine being recreated: this scrape goes without its counters
    }
    using prometheus::MetricType;
    const auto d = [](std::uint64_t v) { return static_cast<double>(v); };
    return {
        oneValue("vkrot_device_submits_total", "Vulkan queue submissions (0 on the CPU backends)",
                 MetricType::Counter, d(s.submits)),
        oneValue("vkrot_engine_calls_total", "Engine operations run", MetricType::Counter,
                 d(s.calls)),
        oneValue("vkrot_engine_queue_waits_total",
                 "Engine calls that waited for another's submission or a free lane",
                 MetricType::Counter, d(s.queueWaits)),
        oneValue("vkrot_engine_bytes_in_total", "Bytes of engine input arrays",
                 MetricType::Counter, d(s.bytesIn)),
        oneValue("vkrot_engine_bytes_out_total", "Bytes of engine output arrays",
                 MetricType::Counter, d(s.bytesOut)),
        oneValue("vkrot_staging_bytes", "Staging memory the engine holds now", MetricType::Gauge,
                 d(s.stagingBytes)),
        oneValue("vkrot_staging_peak_bytes", "Most staging memory the engine held at once",
                 MetricType::Gauge, d(s.peakStagingBytes)),
    };
  }

 private:
  mutable std::mutex mutex_;
  std::function<vkrot::EngineStats()> source_;
};

}  // namespace

struct Metrics::State {
  // vkrot_requests_total's counter of each (method, code), for the methods named here: found
  // once, then read without building the label map and locking the family on every call.
  static constexpr std::array<std::string_view, 12> kMethods = {
      "Rotate", "Slerp", "Compose", "Transform", "Deskew", "RotateStream", "TransformStream",
      "DeskewStream", "TransformCloud", "RegisterRegion", "UnregisterRegion", "Info"};
  static constexpr int kCodes = 17;
  std::array<std::array<std::atomic<prometheus::Counter*>, kCodes>, kMethods.size()> counters{};
  std::shared_ptr<prometheus::Registry> registry = std::make_shared<prometheus::Registry>();
  std::shared_ptr<EngineCollectable> engine = std::make_shared<EngineCollectable>();
  prometheus::Family<prometheus::Counter>& requests =
      prometheus::BuildCounter()
          .Name("vkrot_requests_total")
          .Help("Finished RPCs by method and gRPC status code")
          .Register(*registry);
  prometheus::Family<prometheus::Histogram>& durations =
      prometheus::BuildHistogram()
          .Name("vkrot_request_duration_seconds")
          .Help("Seconds a request spent queued (stage=queue) and computing (stage=compute)")
          .Register(*registry);
  prometheus::Histogram& queueSeconds = durations.Add({{"stage", "queue"}}, durationBuckets());
  prometheus::Histogram& computeSeconds =
      durations.Add({{"stage", "compute"}}, durationBuckets());
  prometheus::Gauge& depthRequests = prometheus::BuildGauge()
                                         .Name("vkrot_queue_depth_requests")
                                         .Help("Requests queued or running now")
                                         .Register(*registry)
                                         .Add({});
  prometheus::Gauge& depthBytes = prometheus::BuildGauge()
                                      .Name("vkrot_queue_depth_bytes")
                                      .Help("Bytes of requests queued or running now")
                                      .Register(*registry)
                                      .Add({});
  prometheus::Gauge& pendingNow = prometheus::BuildGauge()
                                     .Name("vkrot_pending_bytes")
                                     .Help("Bytes --max-pending-bytes charges now for messages being received")
                                     .Register(*registry)
                                     .Add({});
  prometheus::Gauge& pendingPeak = prometheus::BuildGauge()
                                      .Name("vkrot_pending_peak_bytes")
                                      .Help("Most bytes --max-pending-bytes charged at once")
                                      .Register(*registry)
                                      .Add({});
  prometheus::Histogram& batch = prometheus::BuildHistogram()
                                     .Name("vkrot_batch_size")
                                     .Help("Small calls the engine ran together in one batch (one submit; Vulkan backend)")
                                     .Register(*registry)
                                     .Add({}, batchBuckets());
  prometheus::Counter& points = prometheus::BuildCounter()
                                    .Name("vkrot_points_processed_total")
                                    .Help("Points, quaternions or elements processed")
                                    .Register(*registry)
                                    .Add({});
  std::string host;
  std::unique_ptr<prometheus::Exposer> exposer;  // last: stops serving before the rest goes
};

Metrics::Metrics(const std::string& listen) : state_(std::make_shared<State>()) {
  if (listen.empty()) return;
  const ListenAddress address = parseListenAddress(listen);
  if (address.kind != ListenAddress::Kind::Tcp) {
    throw Error(Error::Kind::InvalidArgument,
                "--metrics-listen '" + listen + "': metrics are served over HTTP on host:port");
  }
  if (address.host.starts_with("[")) {
    throw Error(Error::Kind::InvalidArgument,
                "--metrics-listen '" + listen +
                    "': the HTTP server (Debian's civetweb) listens on IPv4 only; give "
                    "127.0.0.1:PORT or 0.0.0.0:PORT");
  }
  // civetweb takes numeric addresses only.
  state_->host = address.host == "localhost" ? "127.0.0.1" : address.host;
  try {
    state_->exposer = std::make_unique<prometheus::Exposer>(
        state_->host + ":" + std::to_string(address.port), 2);
  } catch (const std::exception& e) {
    throw Error(Error::Kind::InvalidArgument,
                "--metrics-listen '" + listen + "': cannot serve HTTP there (" + e.what() + ")");
  }
  state_->exposer->RegisterCollectable(state_->registry);
  state_->exposer->RegisterCollectable(state_->engine);
}

namespace {

// One connection to host:port, closed at once (a numeric host, brackets allowed).
void touch(std::string host, int port) {
  if (host == "0.0.0.0") host = "127.0.0.1";
  if (host == "[::]") host = "[::1]";
  const bool v6 = host.starts_with("[");
  if (v6) host = host.substr(1, host.size() - 2);
  sockaddr_storage storage{};
  socklen_t length = 0;
  if (v6) {
    auto* a = reinterpret_cast<sockaddr_in6*>(&storage);
    a->sin6_family = AF_INET6;
    a->sin6_port = htons(static_cast<std::uint16_t>(port));
    if (inet_pton(AF_INET6, host.c_str(), &a->sin6_addr) != 1) return;
    length = sizeof(*a);
  } else {
    auto* a = reinterpret_cast<sockaddr_in*>(&storage);
    a->sin_family = AF_INET;
    a->sin_port = htons(static_cast<std::uint16_t>(port));
    if (inet_pton(AF_INET, host.c_str(), &a->sin_addr) != 1) return;
    length = sizeof(*a);
  }
  const int fd = socket(storage.ss_family, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return;
  connect(fd, reinterpret_cast<const sockaddr*>(&storage), length);
  close(fd);
}

}  // namespace

Metrics::~Metrics() {
  if (!state_->exposer) return;
  // civetweb's listening thread notices the stop only when its poll() returns, which it does
  // every 2 s when idle: connections to the port wake it, so that stopping takes milliseconds.
  const std::vector<int> ports = state_->exposer->GetListeningPorts();
  std::atomic<bool> stopped{false};
  std::thread waker;
  if (!ports.empty()) {
    waker = std::thread([&stopped, host = state_->host, port = ports.front()] {
      while (!stopped.load()) {
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
        touch(host, port);
      }
    });
  }
  state_->exposer.reset();
  stopped = true;
  if (waker.joinable()) waker.join();
}

std::string Metrics::boundAddress() const {
  if (!state_->exposer) return "";
  const std::vector<int> ports = state_->exposer->GetListeningPorts();
  if (ports.empty()) return "";
  return state_->host + ":" + std::to_string(ports.front());
}

void Metrics::requestFinished(std::string_view method, int grpcCode, double queueSeconds,
                              double computeSeconds) {
  std::atomic<prometheus::Counter*>* slot = nullptr;
  if (grpcCode >= 0 && grpcCode < State::kCodes) {
    for (std::size_t m = 0; m < State::kMethods.size(); ++m) {
      if (State::kMethods[m] == method) {
        slot = &state_->counters[m][static_cast<std::size_t>(grpcCode)];
        break;
      }
    }
  }
  prometheus::Counter* counter = slot != nullptr ? slot->load(std::memory_order_acquire) : nullptr;
  if (counter == nullptr) {
    counter = &state_->requests.Add({{"method", std::string(method)}, {"code", codeName(grpcCode)}});
    if (slot != nullptr) slot->store(counter, std::memory_order_release);
  }
  counter->Increment();
  if (queueSeconds >= 0) state_->queueSeconds.Observe(queueSeconds);
  if (computeSeconds >= 0) state_->computeSeconds.Observe(computeSeconds);
}

void Metrics::pointsProcessed(std::uint64_t n) {
  state_->points.Increment(static_cast<double>(n));
}

void Metrics::batchSize(std::size_t calls) {
  state_->batch.Observe(static_cast<double>(calls));
}

void Metrics::queueDepth(std::int64_t requests, std::int64_t bytes) {
  state_->depthRequests.Set(static_cast<double>(requests));
  state_->depthBytes.Set(static_cast<double>(bytes));
}

void Metrics::pendingBytes(std::uint64_t now, std::uint64_t peak) {
  state_->pendingNow.Set(static_cast<double>(now));
  state_->pendingPeak.Set(static_cast<double>(peak));
}

void Metrics::setEngineStats(std::function<vkrot::EngineStats()> source) {
  state_->engine->set(std::move(source));
}

std::string Metrics::text() const {
  std::vector<prometheus::MetricFamily> families = state_->registry->Collect();
  for (auto& family : state_->engine->Collect()) families.push_back(std::move(family));
  return prometheus::TextSerializer().Serialize(families);
}

}  // namespace vkrot::service
