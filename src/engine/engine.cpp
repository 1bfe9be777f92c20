#include "vkrot/engine.hpp"

#include <cstring>
#include <string>

#include "cpufast/cpufast.hpp"
#include "engine/cpu_backend.hpp"
#include "engine/engine_access.hpp"
#include "engine/uniforms.hpp"
#include "gpu/context.hpp"
#include "gpu/runtime.hpp"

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

BackendChoice resolveBackend(const EngineOptions& options) {
  if (options.backend != Backend::Auto) return {options.backend, "requested"};
  std::vector<DeviceInfo> devices;
  try {
    devices = gpu::listDevices(options.device);
  } catch (const Error& e) {
    // No loader or driver (NoDevice), or enumeration itself failed (Vulkan).
    return {Backend::CpuFast, e.kind() == Error::Kind::NoDevice ? "no Vulkan driver"
                                                                : std::string("Vulkan unavailable: ") + e.what()};
  }
  const std::string selector = gpu::effectiveSelector(options.device);
  if (!selector.empty()) {
    return {Backend::Vulkan, "device '" + selector + "' selected by " +
                                 (options.device.empty() ? "VKROT_DEVICE" : "EngineOptions::device")};
  }
  const DeviceInfo* chosen = nullptr;
  for (const auto& d : devices) {
    if (d.chosen) chosen = &d;
  }
  if (!chosen) return {Backend::CpuFast, devices.empty() ? "no Vulkan device" : "no usable Vulkan device"};
  if (chosen->type == "discrete GPU" || chosen->type == "integrated GPU" || chosen->type == "virtual GPU") {
    return {Backend::Vulkan, "hardware GPU: " + chosen->name + " (" + chosen->type + ")"};
  }
  const bool lavapipe = chosen->name.find("llvmpipe") != std::string::npos;
  return {Backend::CpuFast, "no hardware GPU; " +
                                (lavapipe ? std::string("lavapipe") : chosen->name + " (" + chosen->type + ")") +
                                " is slower"};
}

std::vector<DeviceInfo> listDevices(const std::string& selector) { return gpu::listDevices(selector); }

bool validationLayerAvailable() { return gpu::validationLayerAvailable(); }

struct Engine::Impl {
  Backend backend;
  std::string autoReason;  // why Backend::Auto chose `backend`; empty when it was requested
  std::unique_ptr<gpu::Runtime> gpu;
  std::unique_ptr<cpufast::ThreadPool> pool;

  // Runs `d` on the device, fast(pool) for the CPU fast path, or cpu() for the reference.
  template <class Cpu, class Fast>
  void run(const Dispatch& d, Cpu&& cpu, Fast&& fast) {
    if (gpu) {
      gpu->run(d);
    } else if (pool) {
      fast(*pool);
    } else {
      cpu();
    }
  }
};

namespace {

std::unique_ptr<gpu::Runtime> makeRuntime(const EngineOptions& options) {
  gpu::RuntimeOptions runtime;
  runtime.context.device = options.device;
  runtime.context.validation = options.validation;
  runtime.context.onValidationMessage = options.onValidationMessage;
  runtime.maxStorageBufferRange = options.maxStorageBufferRange;
  runtime.maxWorkGroupCount = options.maxWorkGroupCount;
  runtime.workgroupSize = options.workgroupSize;
  runtime.pipelineCacheDir = options.pipelineCacheDir;
  runtime.forcePlainKernels = options.forcePlainKernels;
  runtime.forceStaging = options.forceStaging;
  runtime.hostImport = options.hostImport;
  return std::make_unique<gpu::Runtime>(runtime);
}

constexpr unsigned kMaxThreads = 1024;

}  // namespace

Engine::Engine(const EngineOptions& options) : impl_(std::make_unique<Impl>()) {
  if (options.threads > kMaxThreads) {
    reject("EngineOptions::threads is " + std::to_string(options.threads) + "; at most " +
           std::to_string(kMaxThreads) + " (0: one per hardware thread)");
  }
  const BackendChoice choice = resolveBackend(options);
  impl_->backend = choice.backend;
  if (options.backend == Backend::Auto) impl_->autoReason = choice.reason;
  if (choice.backend == Backend::Vulkan) {
    const bool pickedByAuto = options.backend == Backend::Auto && gpu::effectiveSelector(options.device).empty();
    try {
      impl_->gpu = makeRuntime(options);
    } catch (const Error& e) {
      if (!pickedByAuto || e.kind() == Error::Kind::InvalidArgument) throw;
      impl_->backend = Backend::CpuFast;
      impl_->autoReason = "the hardware GPU could not be used: " + std::string(e.what());
    }
  }
  if (impl_->backend == Backend::CpuFast) impl_->pool = std::make_unique<cpufast::ThreadPool>(options.threads);
}

Engine::~Engine() = default;

gpu::Runtime* EngineAccess::runtime(Engine& engine) { return engine.impl_->gpu.get(); }
Engine::Engine(Engine&&) noexcept = default;
Engine& Engine::operator=(Engine&&) noexcept = default;

Backend Engine::backend() const { return impl_->backend; }

const DeviceInfo* Engine::device() const { return impl_->gpu ? &impl_->gpu->info() : nullptr; }

std::string Engine::describe() const {
  std::string text;
  if (impl_->gpu) {
    const auto& info = impl_->gpu->info();
    text = "Vulkan: " + info.name + " (" + info.type + ", " + info.driver + ")";
  } else if (impl_->pool) {
    const unsigned n = impl_->pool->size();
    text = std::string("CPU fast path (") + cpufast::instructionSet() + ", " + std::to_string(n) +
           (n == 1 ? " thread)" : " threads)");
  } else {
    text = "CPU reference (scalar)";
  }
  if (!impl_->autoReason.empty()) text += (impl_->gpu ? "; chosen automatically: " : ": ") + impl_->autoReason;
  return text;
}

// ---- rotate by one quaternion

void Engine::rotate(const glm::quat& q, PointSpan points) { rotate(q, ConstPointSpan(points), points); }

void Engine::rotate(const glm::quat& q, ConstPointSpan in, PointSpan out) {
  checkPoints("rotate", in, out);
  const glm::quat unit = engine::unitQuaternion(q, "rotate: the quaternion");
  Dispatch d = pointDispatch(KernelId::RotateQuat, in, out);
  d.push.p0 = toVec4(unit);
  impl_->run(d, [&] { engine::cpuRotateUnit(unit, in, out); },
             [&](auto& pool) { cpufast::rotateUnit(pool, unit, in.data(), out.data(), in.size(), in.stride()); });
}

// ---- rigid transform by one pose

void Engine::transform(const Pose& pose, PointSpan points) {
  transform(pose, ConstPointSpan(points), points);
}

void Engine::transform(const Pose& pose, ConstPointSpan in, PointSpan out) {
  checkPoints("transform", in, out);
  const auto r = engine::rigidParams(pose, "transform: the pose's");
  if (r.t == glm::vec3(0.0f)) {
    // A pure rotation: the rotate kernel, the same formula without the + 0 (which only turned
    // -0 into +0), and on lavapipe its device-tuned form.
    Dispatch d = pointDispatch(KernelId::RotateQuat, in, out);
    d.push.p0 = toVec4(r.q);
    impl_->run(d, [&] { engine::cpuRotateUnit(r.q, in, out); }, [&](auto& pool) {
      cpufast::rotateUnit(pool, r.q, in.data(), out.data(), in.size(), in.stride());
    });
    return;
  }
  Dispatch d = pointDispatch(KernelId::TransformRigid, in, out);
  d.push.p0 = toVec4(r.q);
  d.push.p1 = {r.t.x, r.t.y, r.t.z, 0.0f};
  impl_->run(d, [&] { engine::cpuTransformRigid(r.q, r.t, in, out); }, [&](auto& pool) {
    cpufast::transformRigid(pool, r.q, r.t, in.data(), out.data(), in.size(), in.stride());
  });
}

// ---- per-point interpolation between two poses (de-skew)

void Engine::transformInterpolated(const Pose& start, const Pose& end, std::span<const float> tau,
                                   PointSpan points, bool rotateOnly) {
  transformInterpolated(start, end, tau, ConstPointSpan(points), points, rotateOnly);
}

void Engine::transformInterpolated(const Pose& start, const Pose& end, std::span<const float> tau,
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
  impl_->run(d, [&] { engine::cpuDeskew(k.arc, k.t0, k.dt, tau, rotateOnly, in, out); },
             [&](auto& pool) {
               cpufast::deskew(pool, k.arc, k.t0, k.dt, tau.data(), rotateOnly, in.data(),
                               out.data(), in.size(), in.stride());
             });
}

// ---- rotate by one quaternion per point

void Engine::rotate(std::span<const glm::quat> q, PointSpan points) {
  rotate(q, ConstPointSpan(points), points);
}

void Engine::rotate(std::span<const glm::quat> q, ConstPointSpan in, PointSpan out) {
  checkPoints("rotate", in, out);
  requireSameSize("rotate", "the quaternions", q.size(), "the points", in.size());
  requireDisjoint("rotate", "the quaternions", q.data(), bytesOf(q), "the output", out.data(),
                  out.size() * out.stride() * 4);
  Dispatch d = pointDispatch(KernelId::RotateQuatEach, in, out);
  d.arrays[iface::kBindingIn1] = {q.data(), nullptr, sizeof(glm::quat)};
  impl_->run(d, [&] { engine::cpuRotateEach(q, in, out); },
             [&](auto& pool) { cpufast::rotateEach(pool, q.data(), in.data(), out.data(), in.size(), in.stride()); });
}

// ---- Rodrigues, one axis-angle

void Engine::rotateAxisAngle(const glm::dvec3& axis, double angle, PointSpan points) {
  rotateAxisAngle(axis, angle, ConstPointSpan(points), points);
}

void Engine::rotateAxisAngle(const glm::dvec3& axis, double angle, ConstPointSpan in,
                             PointSpan out) {
  checkPoints("rotateAxisAngle", in, out);
  const auto r = engine::rodriguesParams(axis, angle, "rotateAxisAngle: the");
  Dispatch d = pointDispatch(KernelId::RotateAxisAngle, in, out);
  d.push.p0 = {r.k.x, r.k.y, r.k.z, r.c};
  d.push.p1 = {r.s, r.omc, 0.0f, 0.0f};
  impl_->run(d, [&] { engine::cpuRodrigues(r.k, r.c, r.s, r.omc, in, out); }, [&](auto& pool) {
    cpufast::rodrigues(pool, r.k, r.c, r.s, r.omc, in.data(), out.data(), in.size(), in.stride());
  });
}

// ---- Rodrigues, one axis-angle per point

void Engine::rotateAxisAngle(std::span<const glm::vec4> axisAngle, PointSpan points) {
  rotateAxisAngle(axisAngle, ConstPointSpan(points), points);
}

void Engine::rotateAxisAngle(std::span<const glm::vec4> axisAngle, ConstPointSpan in,
                             PointSpan out) {
  checkPoints("rotateAxisAngle", in, out);
  requireSameSize("rotateAxisAngle", "the axis-angles", axisAngle.size(), "the points", in.size());
  requireDisjoint("rotateAxisAngle", "the axis-angles", axisAngle.data(), bytesOf(axisAngle),
                  "the output", out.data(), out.size() * out.stride() * 4);
  Dispatch d = pointDispatch(KernelId::RotateAxisAngleEach, in, out);
  d.arrays[iface::kBindingIn1] = {axisAngle.data(), nullptr, sizeof(glm::vec4)};
  impl_->run(d, [&] { engine::cpuRodriguesEach(axisAngle, in, out); }, [&](auto& pool) {
    cpufast::rodriguesEach(pool, axisAngle.data(), in.data(), out.data(), in.size(), in.stride());
  });
}

// ---- slerp

void Engine::slerp(std::span<const glm::quat> q0, std::span<const glm::quat> q1,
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
  impl_->run(d, [&] { engine::cpuSlerpEach(q0, q1, t, out, path); },
             [&](auto& pool) { cpufast::slerpEach(pool, q0.data(), q1.data(), t.data(), out.data(), out.size(), path); });
}

void Engine::slerp(const glm::quat& q0, const glm::quat& q1, std::span<const float> t,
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
  impl_->run(d, [&] { engine::cpuSlerpArc(arc, t, out); },
             [&](auto& pool) { cpufast::slerpArc(pool, arc, t.data(), out.data(), out.size()); });
}

// ---- compose

void Engine::compose(std::span<const glm::quat> a, std::span<const glm::quat> b,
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
  impl_->run(d, [&] { engine::cpuComposeEach(a, b, out); },
             [&](auto& pool) { cpufast::composeEach(pool, a.data(), b.data(), out.data(), out.size()); });
}

void Engine::compose(std::span<const glm::quat> a, const glm::quat& b, std::span<glm::quat> out) {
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
  impl_->run(d, [&] { engine::cpuComposeRight(a, b, out); },
             [&](auto& pool) { cpufast::composeRight(pool, a.data(), b, out.data(), out.size()); });
}

}  // namespace vkrot
