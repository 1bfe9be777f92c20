#include "vkrot/engine.hpp"

#include <atomic>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <mutex>
#include <string>
#include <thread>

#include "engine/backend.hpp"
#include "engine/engine_access.hpp"
#include "engine/environment.hpp"
#include "engine/engine_impl.hpp"
#include "engine/ops.hpp"
#include "engine/uniforms.hpp"
#include "gpu/context.hpp"
#include "gpu/runtime.hpp"
#include "gpu/shared_device.hpp"
#include "vkrot/external.hpp"

namespace vkrot {
namespace {

using gpu::Dispatch;
using gpu::KernelId;
using engine::composeEachOp, engine::composeRightOp, engine::deskewOp, engine::rodriguesEachOp,
    engine::rodriguesOp, engine::rotateEachOp, engine::rotateOp, engine::slerpArcOp,
    engine::slerpEachOp, engine::transformOp;

using engine::reject;

// The devices Backend::Auto chooses among: those of a live shared device's instance, else of a
// new instance, which `keep` (when given) receives for the Engine to open its device on.
std::vector<DeviceInfo> enumerate(const EngineOptions& options, std::unique_ptr<gpu::Enumeration>* keep) {
  if (auto known = gpu::SharedDevice::knownDevices({})) return *known;
  gpu::ContextOptions context;
  context.validation = keep && options.validation;
  auto enumeration = std::make_unique<gpu::Enumeration>(context);
  auto devices = enumeration->devices({});
  if (keep) *keep = std::move(enumeration);
  return devices;
}

BackendChoice choose(const EngineOptions& options, std::unique_ptr<gpu::Enumeration>* keep) {
  if (options.backend != Backend::Auto) return {options.backend, "requested"};
  // A selector means that device, driver or no driver: an Engine then fails as Backend::Vulkan
  // would (Error(Kind::NoDevice)), never quietly on the CPU.
  const std::string selector = engine::effectiveSelector(options.device);
  if (!selector.empty()) {
    return {Backend::Vulkan, "device '" + selector + "' selected by " +
                                 (options.device.empty() ? "VKROT_DEVICE" : "EngineOptions::device")};
  }
  std::vector<DeviceInfo> devices;
  try {
    devices = enumerate(options, keep);
  } catch (const Error& e) {
    // No loader or driver (NoDevice), or enumeration itself failed (Vulkan).
    const bool noDriver = e.kind() == Error::Kind::NoDevice && !std::string(e.what()).starts_with("validation");
    return {Backend::CpuFast, noDriver ? "no Vulkan driver" : std::string("Vulkan unavailable: ") + e.what()};
  }
  const DeviceInfo* chosen = nullptr;
  for (const auto& d : devices) {
    if (d.chosen) chosen = &d;
  }
  if (!chosen) return {Backend::CpuFast, devices.empty() ? "no Vulkan device" : "no usable Vulkan device"};
  if (chosen->type == "discrete GPU" || chosen->type == "integrated GPU" || chosen->type == "virtual GPU") {
    return {Backend::Vulkan, "hardware GPU: " + chosen->name + " (" + chosen->type + ")"};
  }
  if (keep) keep->reset();  // not needed after all
  const bool lavapipe = chosen->name.find("llvmpipe") != std::string::npos;
  return {Backend::CpuFast, "no hardware GPU; " +
                                (lavapipe ? std::string("lavapipe") : chosen->name + " (" + chosen->type + ")") +
                                " is slower"};
}

std::unique_ptr<gpu::Runtime> makeRuntime(const EngineOptions& options,
                                          std::unique_ptr<gpu::Enumeration> enumeration,
                                          const ExternalDevice* external = nullptr) {
  gpu::RuntimeOptions runtime;
  if (external) runtime.context.external = *external;
  runtime.context.device = engine::effectiveSelector(options.device);
  runtime.context.validation = options.validation;
  runtime.context.onValidationMessage = options.onValidationMessage;
  runtime.maxStorageBufferRange = options.maxStorageBufferRange;
  runtime.maxWorkGroupCount = options.maxWorkGroupCount;
  runtime.workgroupSize = options.workgroupSize;
  runtime.pipelineCacheDir = engine::pipelineCacheDir(options.pipelineCacheDir);
  runtime.forcePlainKernels = options.forcePlainKernels;
  runtime.forceStaging = options.forceStaging;
  runtime.hostImport = options.hostImport;
  runtime.shareDevice = options.shareDevice;
  runtime.maxStagingBytes = options.maxStagingBytes;
  runtime.stagingIdle = options.stagingIdle;
  runtime.maxBatchDelay = options.maxBatchDelay;
  runtime.enumeration = std::move(enumeration);
  return std::make_unique<gpu::Runtime>(std::move(runtime));
}

constexpr unsigned kMaxThreads = 1024;

}  // namespace

void engine::reject(const std::string& message) { throw Error(Error::Kind::InvalidArgument, message); }

const char* toString(Backend backend) {
  switch (backend) {
    case Backend::Vulkan: return "vulkan";
    case Backend::Cpu: return "cpu";
    case Backend::CpuFast: return "cpu-fast";
    case Backend::Auto: return "auto";
  }
  return "unknown";
}

BackendChoice resolveBackend(const EngineOptions& options) { return choose(options, nullptr); }

std::vector<DeviceInfo> listDevices(const std::string& selector) {
  return gpu::listDevices(engine::effectiveSelector(selector));
}

bool validationLayerAvailable() { return gpu::validationLayerAvailable(); }

Engine::Engine(const EngineOptions& options) : impl_(std::make_unique<Impl>()) {
  if (options.threads > kMaxThreads) {
    reject("EngineOptions::threads is " + std::to_string(options.threads) + "; at most " +
           std::to_string(kMaxThreads) + " (0: one per hardware thread)");
  }
  std::unique_ptr<gpu::Enumeration> enumeration;
  const BackendChoice choice = choose(options, &enumeration);
  impl_->backend = choice.backend;
  if (options.backend == Backend::Auto) impl_->autoReason = choice.reason;
  if (choice.backend == Backend::Vulkan) {
    const bool pickedByAuto = options.backend == Backend::Auto && engine::effectiveSelector(options.device).empty();
    try {
      impl_->exec = engine::makeVulkanBackend(makeRuntime(options, std::move(enumeration)));
    } catch (const Error& e) {
      if (!pickedByAuto || e.kind() == Error::Kind::InvalidArgument) throw;
      impl_->backend = Backend::CpuFast;
      impl_->autoReason = "the hardware GPU could not be used: " + std::string(e.what());
    }
  }
  if (impl_->backend == Backend::CpuFast) impl_->exec = engine::makeCpuFastBackend(options.threads);
  if (impl_->backend == Backend::Cpu) impl_->exec = engine::makeCpuBackend();
}

Engine::Engine(const ExternalDevice& device, const EngineOptions& options) : impl_(std::make_unique<Impl>()) {
  constexpr const char* kCall = "Engine(ExternalDevice): ";
  if (options.backend != Backend::Auto && options.backend != Backend::Vulkan) {
    reject(std::string(kCall) + "the backend is the caller's Vulkan device; EngineOptions::backend is " +
           toString(options.backend) + " (use Auto or Vulkan)");
  }
  if (!options.device.empty()) reject(std::string(kCall) + "EngineOptions::device does not apply: the device is the caller's");
  if (options.validation) {
    reject(std::string(kCall) + "EngineOptions::validation does not apply: enable the validation layer on your own instance");
  }
  impl_->backend = Backend::Vulkan;
  impl_->exec = engine::makeVulkanBackend(makeRuntime(options, nullptr, &device));
}

Engine::~Engine() = default;

gpu::Runtime* EngineAccess::runtime(Engine& engine) { return engine.impl_->exec->runtime(); }
Engine::Engine(Engine&&) noexcept = default;
Engine& Engine::operator=(Engine&&) noexcept = default;

Backend Engine::backend() const { return impl_->backend; }

const DeviceInfo* Engine::device() const { return impl_->exec->device(); }

std::string Engine::describe() const {
  std::string text = impl_->exec->describe();
  if (!impl_->autoReason.empty()) {
    text += (impl_->backend == Backend::Vulkan ? "; chosen automatically: " : ": ") + impl_->autoReason;
  }
  return text;
}

EngineStats Engine::stats() const {
  const auto r = impl_->exec->stats();
  EngineStats s;
  s.calls = impl_->calls;
  s.submits = r.submits;
  s.callsPerSubmit = r.submits ? double(s.calls) / double(r.submits) : 0.0;
  s.bytesIn = impl_->bytesIn;
  s.bytesOut = impl_->bytesOut;
  s.queueWaits = r.queueWaits;
  s.stagingBytes = r.stagingBytes;
  s.peakStagingBytes = r.peakStagingBytes;
  return s;
}

// ---- every operation: the synchronous form runs its Dispatch here, the async one queues it

#define VKROT_OP(SYNC, ASYNC, PARAMS, MAKE)                                  \
  void Engine::SYNC PARAMS { impl_->run(MAKE); }                            \
  Future Engine::ASYNC PARAMS { return impl_->submit([&] { return MAKE; }); }

VKROT_OP(rotate, rotateAsync, (const glm::quat& q, PointSpan points), rotateOp(q, points, points))
VKROT_OP(rotate, rotateAsync, (const glm::quat& q, ConstPointSpan in, PointSpan out), rotateOp(q, in, out))
VKROT_OP(rotate, rotateAsync, (std::span<const glm::quat> q, PointSpan points), rotateEachOp(q, points, points))
VKROT_OP(rotate, rotateAsync, (std::span<const glm::quat> q, ConstPointSpan in, PointSpan out),
         rotateEachOp(q, in, out))
VKROT_OP(rotateAxisAngle, rotateAxisAngleAsync, (const glm::dvec3& axis, double angle, PointSpan points),
         rodriguesOp(axis, angle, points, points))
VKROT_OP(rotateAxisAngle, rotateAxisAngleAsync,
         (const glm::dvec3& axis, double angle, ConstPointSpan in, PointSpan out),
         rodriguesOp(axis, angle, in, out))
VKROT_OP(rotateAxisAngle, rotateAxisAngleAsync, (std::span<const glm::vec4> axisAngle, PointSpan points),
         rodriguesEachOp(axisAngle, points, points))
VKROT_OP(rotateAxisAngle, rotateAxisAngleAsync,
         (std::span<const glm::vec4> axisAngle, ConstPointSpan in, PointSpan out),
         rodriguesEachOp(axisAngle, in, out))
VKROT_OP(slerp, slerpAsync,
         (std::span<const glm::quat> q0, std::span<const glm::quat> q1, std::span<const float> t,
          std::span<glm::quat> out, SlerpPath path),
         slerpEachOp(q0, q1, t, out, path))
VKROT_OP(slerp, slerpAsync,
         (const glm::quat& q0, const glm::quat& q1, std::span<const float> t, std::span<glm::quat> out,
          SlerpPath path),
         slerpArcOp(q0, q1, t, out, path))
VKROT_OP(compose, composeAsync,
         (std::span<const glm::quat> a, std::span<const glm::quat> b, std::span<glm::quat> out),
         composeEachOp(a, b, out))
VKROT_OP(compose, composeAsync, (std::span<const glm::quat> a, const glm::quat& b, std::span<glm::quat> out),
         composeRightOp(a, b, out))
VKROT_OP(transform, transformAsync, (const Pose& pose, PointSpan points), transformOp(pose, points, points))
VKROT_OP(transform, transformAsync, (const Pose& pose, ConstPointSpan in, PointSpan out),
         transformOp(pose, in, out))
VKROT_OP(transformInterpolated, transformInterpolatedAsync,
         (const Pose& start, const Pose& end, std::span<const float> tau, PointSpan points, bool rotateOnly),
         deskewOp(start, end, tau, points, points, rotateOnly))
VKROT_OP(transformInterpolated, transformInterpolatedAsync,
         (const Pose& start, const Pose& end, std::span<const float> tau, ConstPointSpan in, PointSpan out,
          bool rotateOnly),
         deskewOp(start, end, tau, in, out, rotateOnly))

#undef VKROT_OP

}  // namespace vkrot
