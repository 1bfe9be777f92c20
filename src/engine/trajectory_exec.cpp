// The rotation maths' interpolation along a trajectory on the CPU reference and the CPU fast path.
#include <span>

#include "cpufast/trajectory.hpp"
#include "engine/maths_exec.hpp"
#include "vkrot/reference_trajectory.hpp"

namespace vkrot::engine {
namespace {

using gpu::KernelId;

struct KeyframeArgs {
  const float* table;
  std::uint32_t keys;
  const float* t;
  glm::quat* out;
};
KeyframeArgs keyframeArgs(const gpu::Dispatch& d) {
  return {static_cast<const float*>(d.arrays[iface::kBindingIn1].read),
          gpu::params<KernelId::KeyframeSlerp>(d.push).keyCount,
          static_cast<const float*>(d.arrays[iface::kBindingIn0].read),
          static_cast<glm::quat*>(d.arrays[iface::kBindingOut].write)};
}

}  // namespace

bool runTrajectoryReference(const gpu::Dispatch& d) {
  switch (d.kernel) {
    case KernelId::KeyframeSlerp: {
      const KeyframeArgs a = keyframeArgs(d);
      for (std::size_t i = 0; i < d.count; ++i) a.out[i] = ref::keyframeSlerp(a.table, a.keys, a.t[i]);
      return true;
    }
    default: return false;
  }
}

bool runTrajectoryFast(cpufast::ThreadPool& pool, const gpu::Dispatch& d) {
  switch (d.kernel) {
    case KernelId::KeyframeSlerp: {
      const KeyframeArgs a = keyframeArgs(d);
      cpufast::keyframeSlerp(pool, a.table, a.keys, a.t, a.out, d.count);
      return true;
    }
    default: return false;
  }
}

}  // namespace vkrot::engine
