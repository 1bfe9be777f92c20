// The smooth interpolation kernels on the CPU reference and the CPU fast path.
#include "engine/spline_exec.hpp"

#include "cpufast/spline.hpp"
#include "engine/maths_exec.hpp"
#include "vkrot/reference_spline.hpp"

namespace vkrot::engine {
namespace {

using gpu::KernelId;

struct SplineArgs {
  const float* table;
  std::uint32_t keys;
  const float* t;
  void* out;
  cpufast::SplineOutput what;
};
SplineArgs splineArgs(const gpu::Dispatch& d) {
  const std::uint32_t flags = d.push.head.flags;
  const cpufast::SplineOutput what = (flags & iface::kFlagSplineVelocity) != 0       ? cpufast::SplineOutput::Velocity
                                     : (flags & iface::kFlagSplineAcceleration) != 0 ? cpufast::SplineOutput::Acceleration
                                                                                     : cpufast::SplineOutput::Rotation;
  return {static_cast<const float*>(d.arrays[iface::kBindingIn1].read),
          gpu::params<KernelId::KeyframeSlerp>(d.push).keyCount,
          static_cast<const float*>(d.arrays[iface::kBindingIn0].read), d.arrays[iface::kBindingOut].write, what};
}

}  // namespace

bool runSplineReference(const gpu::Dispatch& d) {
  switch (d.kernel) {
    case KernelId::RotationSpline: {
      const SplineArgs a = splineArgs(d);
      for (std::size_t i = 0; i < d.count; ++i) {
        const ref::SplineSample r = ref::rotationSpline(a.table, a.keys, a.t[i]);
        if (a.what == cpufast::SplineOutput::Rotation) {
          static_cast<glm::quat*>(a.out)[i] = r.rotation;
        } else {
          static_cast<glm::vec3*>(a.out)[i] =
              a.what == cpufast::SplineOutput::Velocity ? r.angularVelocity : r.angularAcceleration;
        }
      }
      return true;
    }
    case KernelId::SquadKeyframes: {
      const SplineArgs a = splineArgs(d);
      auto* out = static_cast<glm::quat*>(a.out);
      for (std::size_t i = 0; i < d.count; ++i) out[i] = ref::squadKeyframes(a.table, a.keys, a.t[i]);
      return true;
    }
    default: return false;
  }
}

bool runSplineFast(cpufast::ThreadPool& pool, const gpu::Dispatch& d) {
  switch (d.kernel) {
    case KernelId::RotationSpline: {
      const SplineArgs a = splineArgs(d);
      cpufast::rotationSpline(pool, a.table, a.keys, a.t, a.out, a.what, d.count);
      return true;
    }
    case KernelId::SquadKeyframes: {
      const SplineArgs a = splineArgs(d);
      cpufast::squadKeyframes(pool, a.table, a.keys, a.t, static_cast<glm::quat*>(a.out), d.count);
      return true;
    }
    default: return false;
  }
}

}  // namespace vkrot::engine
