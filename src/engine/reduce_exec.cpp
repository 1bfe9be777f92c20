// The rotation maths' reductions (mean rotation, alignment) on the CPU reference and the CPU fast path.
#include "cpufast/reduce.hpp"
#include "engine/maths_exec.hpp"
#include "vkrot/reference_reduce.hpp"

namespace vkrot::engine {
namespace {

using gpu::KernelId;

const float* weightsOf(const gpu::Dispatch& d, std::uint32_t binding) {
  return (d.push.head.flags & iface::kFlagReduceWeighted) ? static_cast<const float*>(d.arrays[binding].read)
                                                          : nullptr;
}

}  // namespace

bool runReduceReference(const gpu::Dispatch& d) {
  auto* out = static_cast<float*>(d.arrays[iface::kBindingOut].write);
  if (d.kernel == KernelId::ReduceMean) {
    const auto p = gpu::params<KernelId::ReduceMean>(d.push);
    const auto* q = static_cast<const float*>(d.arrays[iface::kBindingIn0].read);
    const float* w = weightsOf(d, iface::kBindingIn1);
    for (std::size_t i = 0; i < d.count; ++i) {
      ref::meanBlockKahan(q + 4 * i * p.blockSize, w ? w + i * p.blockSize : nullptr, p.blockSize,
                          out + i * ref::kMeanSums);
    }
    return true;
  }
  if (d.kernel == KernelId::ReducePairs) {
    const auto p = gpu::params<KernelId::ReducePairs>(d.push);
    const auto* a = static_cast<const float*>(d.arrays[iface::kBindingIn0].read);
    const auto* b = static_cast<const float*>(d.arrays[iface::kBindingIn1].read);
    const float* w = weightsOf(d, iface::kBindingIn2);
    const float oa[3] = {p.offsetA.x, p.offsetA.y, p.offsetA.z};
    const float ob[3] = {p.offsetB.x, p.offsetB.y, p.offsetB.z};
    const std::size_t s = d.pointStride;
    for (std::size_t i = 0; i < d.count; ++i) {
      const std::size_t first = i * p.blockSize;
      ref::pairsBlockKahan(a + s * first, b + s * first, d.pointStride, w ? w + first : nullptr,
                           p.blockSize, oa, ob, out + i * ref::kPairSums);
    }
    return true;
  }
  return false;
}

// CpuFast's partial records are doubles (engine/reduce.cpp allocates them so).
bool runReduceFast(cpufast::ThreadPool& pool, const gpu::Dispatch& d) {
  auto* out = static_cast<double*>(d.arrays[iface::kBindingOut].write);
  if (d.kernel == KernelId::ReduceMean) {
    const auto p = gpu::params<KernelId::ReduceMean>(d.push);
    cpufast::meanPartials(pool, static_cast<const float*>(d.arrays[iface::kBindingIn0].read),
                          weightsOf(d, iface::kBindingIn1), d.count, p.blockSize, out);
    return true;
  }
  if (d.kernel == KernelId::ReducePairs) {
    const auto p = gpu::params<KernelId::ReducePairs>(d.push);
    const float oa[3] = {p.offsetA.x, p.offsetA.y, p.offsetA.z};
    const float ob[3] = {p.offsetB.x, p.offsetB.y, p.offsetB.z};
    cpufast::pairPartials(pool, static_cast<const float*>(d.arrays[iface::kBindingIn0].read),
                          static_cast<const float*>(d.arrays[iface::kBindingIn1].read), d.pointStride,
                          weightsOf(d, iface::kBindingIn2), d.count, p.blockSize, oa, ob, out);
    return true;
  }
  return false;
}

}  // namespace vkrot::engine
