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
#include "engine/future_state.hpp"
#include "engine/uniforms.hpp"
#include "gpu/context.hpp"
#include "gpu/runtime.hpp"
#include "gpu/shared_device.hpp"
#include "engine/op_builders.hpp"
#include "vkrot/external.hpp"

namespace vkrot {
namespace {

using gpu::Dispatch;
using gpu::KernelId;

[[noreturn]] void reject(const std::string& message) {
  throw Error(Error::Kind::InvalidArgument, message);
}

void requireSameSize(const char* call, const char* a, std::size_t na, const char* b,
                     std::size_t nb) {
  if (na != nb) {
    reject(std::string(call) + ": " + a + " has " + std::to_string(na) + " elements but " + b +
           " has " + std::to_string(nb));
  }
}

// Two arrays may be the very same memory (in place) or disjoint; a partial overlap would make
// the result depend on the order elements are processed in.
void requireNoPartialOverlap(const char* call, const char* a, const void* pa, std::size_t bytesA,
                             const char* b, const void* pb, std::size_t bytesB) {
  if (bytesA == 0 || bytesB == 0 || pa == pb) return;
  const auto* x = static_cast<const std::byte*>(pa);
  const auto* y = static_cast<const std::byte*>(pb);
  if (x < y + bytesB && y < x + bytesA) {
    reject(std::string(call) + ": " + a + " and " + b +
           " overlap partially; pass the same array for in-place work, or disjoint arrays");
  }
}

void requireDisjoint(const char* call, const char* a, const void* pa, std::size_t bytesA,
                     const char* b, const void* pb, std::size_t bytesB) {
  if (bytesA == 0 || bytesB == 0) return;
  requireNoPartialOverlap(call, a, pa, bytesA, b, pb, bytesB);
  if (pa == pb) reject(std::string(call) + ": " + a + " and " + b + " must not be the same array");
}

void checkPoints(const char* call, ConstPointSpan in, PointSpan out) {
  if (in.stride() != out.stride()) {
    reject(std::string(call) + ": input and output points have different layouts (" +
           (in.stride() == 3 ? "vec3" : "vec4") + " vs " + (out.stride() == 3 ? "vec3" : "vec4") + ")");
  }
  requireSameSize(call, "the input", in.size(), "the output", out.size());
  requireNoPartialOverlap(call, "the input", in.data(), in.size() * in.stride() * 4, "the output",
                          out.data(), out.size() * out.stride() * 4);
}

template <class T>
std::size_t bytesOf(std::span<T> s) {
  return s.size_bytes();
}

Dispatch pointDispatch(KernelId kernel, ConstPointSpan in, PointSpan out) {
  Dispatch d;
  d.kernel = kernel;
  d.pointStride = in.stride();
  d.count = in.size();
  d.arrays[iface::kBindingOut] = {nullptr, out.data(), in.stride() * 4u};
  d.arrays[iface::kBindingIn0] = {in.data(), nullptr, in.stride() * 4u};
  return d;
}

iface::vec4 toVec4(const glm::quat& q) { return {q.x, q.y, q.z, q.w}; }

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

// ---- the operations: validated, uniforms prepared, as one Dispatch for any backend

Dispatch rotateOp(const glm::quat& q, ConstPointSpan in, PointSpan out) {
  checkPoints("rotate", in, out);
  const glm::quat unit = engine::unitQuaternion(q, "rotate: the quaternion");
  Dispatch d = pointDispatch(KernelId::RotateQuat, in, out);
  d.push.p0 = toVec4(unit);
  return d;
}

Dispatch transformOp(const Pose& pose, ConstPointSpan in, PointSpan out) {
  checkPoints("transform", in, out);
  const auto r = engine::rigidParams(pose, "transform: the pose's");
  // A pure rotation: the rotate kernel, the same formula without the + 0 (which only turned
  // -0 into +0), and on lavapipe its device-tuned form.
  Dispatch d = pointDispatch(r.t == glm::vec3(0.0f) ? KernelId::RotateQuat : KernelId::TransformRigid, in, out);
  d.push.p0 = toVec4(r.q);
  d.push.p1 = {r.t.x, r.t.y, r.t.z, 0.0f};
  return d;
}

Dispatch deskewOp(const Pose& start, const Pose& end, std::span<const float> tau,
                  ConstPointSpan in, PointSpan out, bool rotateOnly) {
  constexpr const char* kCall = "transformInterpolated";
  checkPoints(kCall, in, out);
  requireSameSize(kCall, "tau", tau.size(), "the points", in.size());
  requireDisjoint(kCall, "tau", tau.data(), bytesOf(tau), "the output", out.data(),
                  out.size() * out.stride() * 4);
  const auto k = engine::deskewParams(start, end, kCall);
  Dispatch d = pointDispatch(KernelId::Deskew, in, out);
  d.push.p0 = toVec4(k.arc.a);
  d.push.p1 = toVec4(k.arc.b);
  d.push.p2 = {k.arc.omega, k.arc.sincOmega, 0.0f, 0.0f};
  d.push.p3 = {k.t0.x, k.t0.y, k.t0.z, 0.0f};
  d.push.p4 = {k.dt.x, k.dt.y, k.dt.z, 0.0f};
  d.push.flags = rotateOnly ? iface::kFlagRotateOnly : 0u;
  d.arrays[iface::kBindingIn1] = {tau.data(), nullptr, sizeof(float)};
  return d;
}

Dispatch rotateEachOp(std::span<const glm::quat> q, ConstPointSpan in, PointSpan out) {
  checkPoints("rotate", in, out);
  requireSameSize("rotate", "the quaternions", q.size(), "the points", in.size());
  requireDisjoint("rotate", "the quaternions", q.data(), bytesOf(q), "the output", out.data(),
                  out.size() * out.stride() * 4);
  Dispatch d = pointDispatch(KernelId::RotateQuatEach, in, out);
  d.arrays[iface::kBindingIn1] = {q.data(), nullptr, sizeof(glm::quat)};
  return d;
}

Dispatch rodriguesOp(const glm::dvec3& axis, double angle, ConstPointSpan in, PointSpan out) {
  checkPoints("rotateAxisAngle", in, out);
  const auto r = engine::rodriguesParams(axis, angle, "rotateAxisAngle: the");
  Dispatch d = pointDispatch(KernelId::RotateAxisAngle, in, out);
  d.push.p0 = {r.k.x, r.k.y, r.k.z, r.c};
  d.push.p1 = {r.s, r.omc, 0.0f, 0.0f};
  return d;
}

Dispatch rodriguesEachOp(std::span<const glm::vec4> axisAngle, ConstPointSpan in, PointSpan out) {
  checkPoints("rotateAxisAngle", in, out);
  requireSameSize("rotateAxisAngle", "the axis-angles", axisAngle.size(), "the points", in.size());
  requireDisjoint("rotateAxisAngle", "the axis-angles", axisAngle.data(), bytesOf(axisAngle),
                  "the output", out.data(), out.size() * out.stride() * 4);
  Dispatch d = pointDispatch(KernelId::RotateAxisAngleEach, in, out);
  d.arrays[iface::kBindingIn1] = {axisAngle.data(), nullptr, sizeof(glm::vec4)};
  return d;
}

Dispatch slerpEachOp(std::span<const glm::quat> q0, std::span<const glm::quat> q1,
                     std::span<const float> t, std::span<glm::quat> out, SlerpPath path) {
  requireSameSize("slerp", "q0", q0.size(), "q1", q1.size());
  requireSameSize("slerp", "q0", q0.size(), "t", t.size());
  requireSameSize("slerp", "q0", q0.size(), "the output", out.size());
  requireNoPartialOverlap("slerp", "q0", q0.data(), bytesOf(q0), "the output", out.data(), bytesOf(out));
  requireNoPartialOverlap("slerp", "q1", q1.data(), bytesOf(q1), "the output", out.data(), bytesOf(out));
  requireDisjoint("slerp", "t", t.data(), bytesOf(t), "the output", out.data(), bytesOf(out));
  Dispatch d;
  d.kernel = KernelId::SlerpEach;
  d.count = q0.size();
  d.push.flags = path == SlerpPath::Shortest ? iface::kFlagSlerpShortest : 0u;
  d.arrays[iface::kBindingOut] = {nullptr, out.data(), sizeof(glm::quat)};
  d.arrays[iface::kBindingIn0] = {q0.data(), nullptr, sizeof(glm::quat)};
  d.arrays[iface::kBindingIn1] = {q1.data(), nullptr, sizeof(glm::quat)};
  d.arrays[iface::kBindingIn2] = {t.data(), nullptr, sizeof(float)};
  return d;
}

Dispatch slerpArcOp(const glm::quat& q0, const glm::quat& q1, std::span<const float> t,
                    std::span<glm::quat> out, SlerpPath path) {
  requireSameSize("slerp", "t", t.size(), "the output", out.size());
  requireDisjoint("slerp", "t", t.data(), bytesOf(t), "the output", out.data(), bytesOf(out));
  const auto arc = engine::slerpArc(q0, q1, path, "slerp:");
  Dispatch d;
  d.kernel = KernelId::SlerpArc;
  d.count = t.size();
  d.push.p0 = toVec4(arc.a);
  d.push.p1 = toVec4(arc.b);
  d.push.p2 = {arc.omega, arc.sincOmega, 0.0f, 0.0f};
  d.arrays[iface::kBindingOut] = {nullptr, out.data(), sizeof(glm::quat)};
  d.arrays[iface::kBindingIn0] = {t.data(), nullptr, sizeof(float)};
  return d;
}

Dispatch composeEachOp(std::span<const glm::quat> a, std::span<const glm::quat> b,
                       std::span<glm::quat> out) {
  requireSameSize("compose", "a", a.size(), "b", b.size());
  requireSameSize("compose", "a", a.size(), "the output", out.size());
  requireNoPartialOverlap("compose", "a", a.data(), bytesOf(a), "the output", out.data(), bytesOf(out));
  requireNoPartialOverlap("compose", "b", b.data(), bytesOf(b), "the output", out.data(), bytesOf(out));
  Dispatch d;
  d.kernel = KernelId::ComposeEach;
  d.count = a.size();
  d.arrays[iface::kBindingOut] = {nullptr, out.data(), sizeof(glm::quat)};
  d.arrays[iface::kBindingIn0] = {a.data(), nullptr, sizeof(glm::quat)};
  d.arrays[iface::kBindingIn1] = {b.data(), nullptr, sizeof(glm::quat)};
  return d;
}

Dispatch composeRightOp(std::span<const glm::quat> a, const glm::quat& b, std::span<glm::quat> out) {
  requireSameSize("compose", "a", a.size(), "the output", out.size());
  requireNoPartialOverlap("compose", "a", a.data(), bytesOf(a), "the output", out.data(), bytesOf(out));
  // Validated like a rotation, but used as given: the product keeps |a||b|.
  (void)engine::unitQuaternion(b, "compose: the right-hand quaternion b");
  Dispatch d;
  d.kernel = KernelId::ComposeRight;
  d.count = a.size();
  d.push.p0 = toVec4(b);
  d.arrays[iface::kBindingOut] = {nullptr, out.data(), sizeof(glm::quat)};
  d.arrays[iface::kBindingIn0] = {a.data(), nullptr, sizeof(glm::quat)};
  return d;
}

}  // namespace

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

struct Engine::Impl {
  Backend backend;
  std::string autoReason;  // why Backend::Auto chose `backend`; empty when it was requested
  std::unique_ptr<engine::ExecBackend> exec;
  std::atomic<std::uint64_t> calls{0}, bytesIn{0}, bytesOut{0};

  // The async queue and its workers (started on the first async call).
  struct Task {
    Dispatch d;
    std::shared_ptr<detail::FutureState> state;
  };
  std::mutex queueMutex;
  std::condition_variable queueChanged;
  std::deque<Task> queue;
  std::vector<std::thread> workers;
  bool stopping = false;

  ~Impl() {
    {
      std::lock_guard lock(queueMutex);
      stopping = true;
    }
    queueChanged.notify_all();
    for (auto& w : workers) w.join();
  }

  void run(const Dispatch& d) {
    ++calls;
    const std::uint32_t bindings = gpu::kernelSpec(d.kernel).bindings;
    for (std::uint32_t b = 0; b < bindings; ++b) {
      (b == iface::kBindingOut ? bytesOut : bytesIn) += d.count * d.arrays[b].elementBytes;
    }
    exec->run(d);
  }

  template <class Make>
  Future submit(Make&& make) {
    auto state = std::make_shared<detail::FutureState>();
    Dispatch d;
    try {
      d = make();
    } catch (...) {
      state->finish(std::current_exception());  // rejected before it joins any batch
      return Future(state);
    }
    {
      std::lock_guard lock(queueMutex);
      queue.push_back({d, state});
      if (workers.size() < exec->asyncWorkers() && workers.size() < queue.size()) {
        workers.emplace_back([this] { work(); });
      }
    }
    queueChanged.notify_one();
    return Future(state);
  }

  void work() {
    std::unique_lock lock(queueMutex);
    for (;;) {
      queueChanged.wait(lock, [&] { return stopping || !queue.empty(); });
      if (queue.empty()) return;  // stopping, and every accepted call has run
      Task task = std::move(queue.front());
      queue.pop_front();
      lock.unlock();
      if (task.state->start()) {
        std::exception_ptr error;
        try {
          run(task.d);
        } catch (...) {
          error = std::current_exception();
        }
        task.state->finish(error);
      }
      lock.lock();
    }
  }
};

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

// ---- the same Dispatches for Recorder (src/engine/record.cpp), which passes the ranges of the
// caller's buffers as addresses of a synthetic space (see there).
namespace engine::builders {
Dispatch rotate(const glm::quat& q, ConstPointSpan in, PointSpan out) { return rotateOp(q, in, out); }
Dispatch rotateEach(std::span<const glm::quat> q, ConstPointSpan in, PointSpan out) {
  return rotateEachOp(q, in, out);
}
Dispatch rotateAxisAngle(const glm::dvec3& axis, double angle, ConstPointSpan in, PointSpan out) {
  return rodriguesOp(axis, angle, in, out);
}
Dispatch rotateAxisAngleEach(std::span<const glm::vec4> axisAngle, ConstPointSpan in, PointSpan out) {
  return rodriguesEachOp(axisAngle, in, out);
}
Dispatch transform(const Pose& pose, ConstPointSpan in, PointSpan out) { return transformOp(pose, in, out); }
Dispatch transformInterpolated(const Pose& start, const Pose& end, std::span<const float> tau, ConstPointSpan in,
                               PointSpan out, bool rotateOnly) {
  return deskewOp(start, end, tau, in, out, rotateOnly);
}
Dispatch slerp(std::span<const glm::quat> q0, std::span<const glm::quat> q1, std::span<const float> t,
               std::span<glm::quat> out, SlerpPath path) {
  return slerpEachOp(q0, q1, t, out, path);
}
Dispatch slerpArc(const glm::quat& q0, const glm::quat& q1, std::span<const float> t, std::span<glm::quat> out,
                  SlerpPath path) {
  return slerpArcOp(q0, q1, t, out, path);
}
Dispatch compose(std::span<const glm::quat> a, std::span<const glm::quat> b, std::span<glm::quat> out) {
  return composeEachOp(a, b, out);
}
Dispatch composeRight(std::span<const glm::quat> a, const glm::quat& b, std::span<glm::quat> out) {
  return composeRightOp(a, b, out);
}
}  // namespace engine::builders

}  // namespace vkrot
