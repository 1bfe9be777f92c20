// The three ExecBackends: each reads a Dispatch's parameters through its kernel's parameter
// struct (shaders/interface.h, filled in ops.cpp) and runs the kernel's counterpart.
#include <span>
#include <stdexcept>
#include <string>

#include "cpufast/cpufast.hpp"
#include "engine/backend.hpp"
#include "engine/cpu_backend.hpp"
#include "engine/maths_exec.hpp"

namespace vkrot::engine {
namespace {

using gpu::Dispatch;
using gpu::KernelId;

glm::quat quatOf(const iface::vec4& v) {
  glm::quat q;
  q.x = v.x;
  q.y = v.y;
  q.z = v.z;
  q.w = v.w;
  return q;
}
glm::vec3 vec3Of(const iface::vec3& v) { return {v.x, v.y, v.z}; }
ref::SlerpArc<float> arcOf(const iface::SlerpArcParams& p) { return {quatOf(p.a), quatOf(p.b), p.omega, p.sincOmega}; }

// Kernel K's parameters as the Engine stored them (interface.h's struct for K).
template <KernelId K>
gpu::ParamsOf<K> paramsOf(const Dispatch& d) {
  return gpu::params<K>(d.push);
}

// The typed views of a Dispatch's arrays.
struct Arrays {
  const Dispatch& d;
  template <class T>
  const T* in(std::uint32_t b) const { return static_cast<const T*>(d.arrays[b].read); }
  template <class T>
  std::span<const T> inSpan(std::uint32_t b) const { return {in<T>(b), d.count}; }
  float* outFloats() const { return static_cast<float*>(d.arrays[iface::kBindingOut].write); }
  glm::quat* outQuats() const { return static_cast<glm::quat*>(d.arrays[iface::kBindingOut].write); }
  std::span<glm::quat> outQuatSpan() const { return {outQuats(), d.count}; }
  const float* inPoints() const { return in<float>(iface::kBindingIn0); }
  ConstPointSpan inPointSpan() const {
    if (d.pointStride == 3) return std::span<const glm::vec3>(in<glm::vec3>(iface::kBindingIn0), d.count);
    return std::span<const glm::vec4>(in<glm::vec4>(iface::kBindingIn0), d.count);
  }
  PointSpan outPointSpan() const {
    auto* p = d.arrays[iface::kBindingOut].write;
    if (d.pointStride == 3) return std::span<glm::vec3>(static_cast<glm::vec3*>(p), d.count);
    return std::span<glm::vec4>(static_cast<glm::vec4*>(p), d.count);
  }
};

class CpuBackend final : public ExecBackend {
 public:
  void run(const Dispatch& d) override {
    const Arrays a{d};
    switch (d.kernel) {
      case KernelId::RotateQuat:
        return cpuRotateUnit(quatOf(paramsOf<KernelId::RotateQuat>(d).q), a.inPointSpan(), a.outPointSpan());
      case KernelId::TransformRigid: {
        const auto p = paramsOf<KernelId::TransformRigid>(d);
        return cpuTransformRigid(quatOf(p.q), vec3Of(p.t), a.inPointSpan(), a.outPointSpan());
      }
      case KernelId::Deskew: {
        const auto p = paramsOf<KernelId::Deskew>(d);
        return cpuDeskew(arcOf(p.arc), vec3Of(p.t0), vec3Of(p.dt), a.inSpan<float>(iface::kBindingIn1),
                         (d.push.head.flags & iface::kFlagRotateOnly) != 0, a.inPointSpan(), a.outPointSpan());
      }
      case KernelId::RotateQuatEach:
        return cpuRotateEach(a.inSpan<glm::quat>(iface::kBindingIn1), a.inPointSpan(), a.outPointSpan());
      case KernelId::RotateAxisAngle: {
        const auto p = paramsOf<KernelId::RotateAxisAngle>(d);
        return cpuRodrigues(vec3Of(p.axis), p.cosAngle, p.sinAngle, p.oneMinusCos, a.inPointSpan(), a.outPointSpan());
      }
      case KernelId::RotateAxisAngleEach:
        return cpuRodriguesEach(a.inSpan<glm::vec4>(iface::kBindingIn1), a.inPointSpan(), a.outPointSpan());
      case KernelId::SlerpEach:
        return cpuSlerpEach(a.inSpan<glm::quat>(iface::kBindingIn0), a.inSpan<glm::quat>(iface::kBindingIn1),
                            a.inSpan<float>(iface::kBindingIn2), a.outQuatSpan(), slerpPath(d));
      case KernelId::SlerpArc:
        return cpuSlerpArc(arcOf(paramsOf<KernelId::SlerpArc>(d)), a.inSpan<float>(iface::kBindingIn0), a.outQuatSpan());
      case KernelId::ComposeEach:
        return cpuComposeEach(a.inSpan<glm::quat>(iface::kBindingIn0), a.inSpan<glm::quat>(iface::kBindingIn1),
                              a.outQuatSpan());
      case KernelId::ComposeRight:
        return cpuComposeRight(a.inSpan<glm::quat>(iface::kBindingIn0), quatOf(paramsOf<KernelId::ComposeRight>(d).b),
                               a.outQuatSpan());
      default: break;
    }
    if (runMathsReference(d)) return;
    throw std::logic_error(std::string("the CPU reference has no kernel ") + gpu::kernelSpec(d.kernel).name);
  }
  std::string describe() const override { return "CPU reference (scalar)"; }

  static SlerpPath slerpPath(const Dispatch& d) {
    return (d.push.head.flags & iface::kFlagSlerpShortest) ? SlerpPath::Shortest : SlerpPath::Direct;
  }
};

class CpuFastBackend final : public ExecBackend {
 public:
  explicit CpuFastBackend(unsigned threads) : pool_(threads) {}
  void run(const Dispatch& d) override {
    const Arrays a{d};
    const std::size_t n = d.count;
    const std::uint32_t s = d.pointStride;
    switch (d.kernel) {
      case KernelId::RotateQuat:
        return cpufast::rotateUnit(pool_, quatOf(paramsOf<KernelId::RotateQuat>(d).q), a.inPoints(), a.outFloats(), n, s);
      case KernelId::TransformRigid: {
        const auto p = paramsOf<KernelId::TransformRigid>(d);
        return cpufast::transformRigid(pool_, quatOf(p.q), vec3Of(p.t), a.inPoints(), a.outFloats(), n, s);
      }
      case KernelId::Deskew: {
        const auto p = paramsOf<KernelId::Deskew>(d);
        return cpufast::deskew(pool_, arcOf(p.arc), vec3Of(p.t0), vec3Of(p.dt), a.in<float>(iface::kBindingIn1),
                               (d.push.head.flags & iface::kFlagRotateOnly) != 0, a.inPoints(), a.outFloats(), n, s);
      }
      case KernelId::RotateQuatEach:
        return cpufast::rotateEach(pool_, a.in<glm::quat>(iface::kBindingIn1), a.inPoints(), a.outFloats(), n, s);
      case KernelId::RotateAxisAngle: {
        const auto p = paramsOf<KernelId::RotateAxisAngle>(d);
        return cpufast::rodrigues(pool_, vec3Of(p.axis), p.cosAngle, p.sinAngle, p.oneMinusCos, a.inPoints(),
                                  a.outFloats(), n, s);
      }
      case KernelId::RotateAxisAngleEach:
        return cpufast::rodriguesEach(pool_, a.in<glm::vec4>(iface::kBindingIn1), a.inPoints(), a.outFloats(), n, s);
      case KernelId::SlerpEach:
        return cpufast::slerpEach(pool_, a.in<glm::quat>(iface::kBindingIn0), a.in<glm::quat>(iface::kBindingIn1),
                                  a.in<float>(iface::kBindingIn2), a.outQuats(), n, CpuBackend::slerpPath(d));
      case KernelId::SlerpArc:
        return cpufast::slerpArc(pool_, arcOf(paramsOf<KernelId::SlerpArc>(d)), a.in<float>(iface::kBindingIn0),
                                 a.outQuats(), n);
      case KernelId::ComposeEach:
        return cpufast::composeEach(pool_, a.in<glm::quat>(iface::kBindingIn0), a.in<glm::quat>(iface::kBindingIn1),
                                    a.outQuats(), n);
      case KernelId::ComposeRight:
        return cpufast::composeRight(pool_, a.in<glm::quat>(iface::kBindingIn0),
                                     quatOf(paramsOf<KernelId::ComposeRight>(d).b), a.outQuats(), n);
      default: break;
    }
    if (runMathsFast(pool_, d)) return;
    throw std::logic_error(std::string("the CPU fast path has no kernel ") + gpu::kernelSpec(d.kernel).name);
  }
  std::string describe() const override {
    const unsigned n = pool_.size();
    return std::string("CPU fast path (") + cpufast::instructionSet() + ", " + std::to_string(n) +
           (n == 1 ? " thread)" : " threads)");
  }

 private:
  cpufast::ThreadPool pool_;
};

class VulkanBackend final : public ExecBackend {
 public:
  explicit VulkanBackend(std::unique_ptr<gpu::Runtime> runtime) : runtime_(std::move(runtime)) {}
  void run(const Dispatch& d) override { runtime_->run(d); }
  std::string describe() const override {
    const auto& info = runtime_->info();
    return "Vulkan: " + info.name + " (" + info.type + ", " + info.driver + ")";
  }
  const DeviceInfo* device() const override { return &runtime_->info(); }
  gpu::Runtime* runtime() override { return runtime_.get(); }
  gpu::RuntimeStats stats() const override { return runtime_->stats(); }
  unsigned asyncWorkers() const override { return 4; }

 private:
  std::unique_ptr<gpu::Runtime> runtime_;
};

}  // namespace

std::unique_ptr<ExecBackend> makeCpuBackend() { return std::make_unique<CpuBackend>(); }
std::unique_ptr<ExecBackend> makeCpuFastBackend(unsigned threads) {
  return std::make_unique<CpuFastBackend>(threads);
}
std::unique_ptr<ExecBackend> makeVulkanBackend(std::unique_ptr<gpu::Runtime> runtime) {
  return std::make_unique<VulkanBackend>(std::move(runtime));
}

}  // namespace vkrot::engine
