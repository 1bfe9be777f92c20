// ServiceCore: the one Engine (recreated after a device loss), the drain, the call metrics.
#include <thread>

#include "engine/engine_access.hpp"
#include "rotation_service.hpp"
#include "vkrot/error.hpp"

namespace vkrot::service {

ServiceCore::ServiceCore(const ServeOptions& options, Logger& log)
    : options_(options),
      log_(log),
      admission_(options.maxQueueBytes),
      regions_(options.maxRegions, std::uint64_t(1) << 40),
      metrics_(std::make_unique<Metrics>(options.metricsListen)),
      pool_(options.workers) {
  metrics_->setEngineStats([this] {
    const std::shared_ptr<Engine> e = engine();
    return e ? e->stats() : EngineStats{};
  });
}

void ServiceCore::finished(std::string_view method, int code, double queueSeconds, double computeSeconds) {
  metrics_->requestFinished(method, code, queueSeconds, computeSeconds);
  metrics_->queueDepth(admission_.requests(), static_cast<std::int64_t>(admission_.bytesInUse()));
}

ServiceCore::~ServiceCore() {
  pool_.stop();
  if (recovery_.joinable()) recovery_.join();
}

EngineOptions ServiceCore::engineOptions() const {
  EngineOptions o;
  o.backend = options_.backend;
  o.device = options_.device;
  o.maxBatchDelay = std::chrono::microseconds(options_.maxBatchDelayUs);
  // The server's one Engine owns its device: after a device loss the new Engine gets a fresh
  // one rather than the process-wide shared device that was lost.
  o.shareDevice = false;
  return o;
}

std::shared_ptr<Engine> ServiceCore::makeEngine() const {
  auto engine = std::make_shared<Engine>(engineOptions());
  // vkrot_batch_size: the batches of small calls the Vulkan runtime forms (concurrent small
  // calls from any clients packed into one submit). The CPU backends run each call alone.
  if (gpu::Runtime* runtime = EngineAccess::runtime(*engine)) {
    Metrics* metrics = metrics_.get();
    runtime->setSmallBatchObserver([metrics](std::size_t calls) { metrics->batchSize(calls); });
  }
  return engine;
}

void ServiceCore::start() {
  auto engine = makeEngine();
  inlineSmallCalls_ = engine->backend() != Backend::Vulkan && options_.testCallDelay.count() == 0;
  std::lock_guard lock(engineMutex_);
  engine_ = std::move(engine);
}

std::shared_ptr<Engine> ServiceCore::engine() const {
  std::lock_guard lock(engineMutex_);
  return engine_;
}

void ServiceCore::beginDrain() {
  tracker_.beginDrain();
  draining_ = true;
  if (setServing) setServing(false);
}

void ServiceCore::deviceLost(const std::shared_ptr<Engine>& failed) {
  std::lock_guard lock(engineMutex_);
  if (engine_ != failed || recovering_) return;
  recovering_ = true;
  deviceLosses++;
  if (setServing) setServing(false);
  log_.write(LogLine("device-lost").add("action", "recreating the engine"));
  if (recovery_.joinable()) recovery_.join();
  recovery_ = std::thread([this] {
    try {
      if (options_.testFailRecreate) throw Error(Error::Kind::NoDevice, "--test-fail-recreate: no device");
      auto fresh = makeEngine();
      const std::string description = fresh->describe();
      {
        std::lock_guard inner(engineMutex_);
        engine_ = std::move(fresh);
      }
      recovering_ = false;
      log_.write(LogLine("device-recovered").add("description", description));
      if (setServing && !draining_) setServing(true);
    } catch (const std::exception& e) {
      log_.write(LogLine("fatal").add("message", std::string("the engine cannot be recreated: ") + e.what()));
      if (onFatal) onFatal(4);
    }
  });
}

}  // namespace vkrot::service
