// The rotation maths' batched conversions and element-wise operations on the CPU reference (one
// element after another) and the CPU fast path (over the thread pool): cpufast/convert.hpp.
#include "cpufast/convert.hpp"
#include "engine/maths_exec.hpp"

namespace vkrot::engine {
namespace {

struct ConvertArgs {
  const float* in0;
  const float* in1;
  void* out;
};
ConvertArgs argsOf(const gpu::Dispatch& d) {
  return {static_cast<const float*>(d.arrays[iface::kBindingIn0].read),
          static_cast<const float*>(d.arrays[iface::kBindingIn1].read), d.arrays[iface::kBindingOut].write};
}

}  // namespace

bool runConvertReference(const gpu::Dispatch& d) {
  const ConvertArgs a = argsOf(d);
  if (d.kernel == gpu::KernelId::ConvertRotation) {
    const auto p = gpu::params<gpu::KernelId::ConvertRotation>(d.push);
    for (std::size_t i = 0; i < d.count; ++i) cpufast::convertElement(p, a.in0, a.out, i);
    return true;
  }
  if (d.kernel == gpu::KernelId::QuatPair) {
    const auto p = gpu::params<gpu::KernelId::QuatPair>(d.push);
    for (std::size_t i = 0; i < d.count; ++i) cpufast::pairElement(p.op, a.in0, a.in1, static_cast<float*>(a.out), i);
    return true;
  }
  return false;
}

bool runConvertFast(cpufast::ThreadPool& pool, const gpu::Dispatch& d) {
  const ConvertArgs a = argsOf(d);
  if (d.kernel == gpu::KernelId::ConvertRotation) {
    cpufast::convertRotations(pool, gpu::params<gpu::KernelId::ConvertRotation>(d.push), a.in0, a.out, d.count);
    return true;
  }
  if (d.kernel == gpu::KernelId::QuatPair) {
    cpufast::quatPair(pool, gpu::params<gpu::KernelId::QuatPair>(d.push).op, a.in0, a.in1,
                      static_cast<float*>(a.out), d.count);
    return true;
  }
  return false;
}

}  // namespace vkrot::engine
