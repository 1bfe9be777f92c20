// The rotation maths' interpolation along a trajectory on the CPU reference and the CPU fast path.
#include <span>

#include "cpufast/spline.hpp"
#include "cpufast/trajectory.hpp"
#include "engine/maths_exec.hpp"
#include "engine/spline_exec.hpp"
#include "vkrot/reference_spline.hpp"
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

// deskew_keyframes: ref::deskewKeyframes (ref::deskewSpline with kFlagDeskewSpline) on elements
// [begin, end).
void deskewKeyframesRange(const gpu::Dispatch& d, std::size_t begin, std::size_t end) {
  const auto* table = static_cast<const float*>(d.arrays[iface::kBindingIn2].read);
  const std::uint32_t keys = gpu::params<KernelId::DeskewKeyframes>(d.push).keyCount;
  const auto* t = static_cast<const float*>(d.arrays[iface::kBindingIn1].read);
  const auto* in = static_cast<const float*>(d.arrays[iface::kBindingIn0].read);
  auto* out = static_cast<float*>(d.arrays[iface::kBindingOut].write);
  const bool rotateOnly = (d.push.head.flags & iface::kFlagRotateOnly) != 0;
  const auto deskew = (d.push.head.flags & iface::kFlagDeskewSpline) != 0 ? ref::deskewSpline : ref::deskewKeyframes;
  const std::size_t stride = d.pointStride;
  for (std::size_t i = begin; i < end; ++i) {
    const float* p = in + stride * i;
    const float w = stride == 4 ? p[3] : 0.0f;
    const glm::vec3 r = deskew(table, keys, t[i], glm::vec3(p[0], p[1], p[2]), rotateOnly);
    float* o = out + stride * i;
    o[0] = r.x;
    o[1] = r.y;
    o[2] = r.z;
    if (stride == 4) o[3] = w;
  }
}

}  // namespace

bool runTrajectoryReference(const gpu::Dispatch& d) {
  switch (d.kernel) {
    case KernelId::KeyframeSlerp: {
      const KeyframeArgs a = keyframeArgs(d);
      for (std::size_t i = 0; i < d.count; ++i) a.out[i] = ref::keyframeSlerp(a.table, a.keys, a.t[i]);
      return true;
    }
    case KernelId::DeskewKeyframes: deskewKeyframesRange(d, 0, d.count); return true;
    default: return runSplineReference(d);  // spline_exec.cpp
  }
}

bool runTrajectoryFast(cpufast::ThreadPool& pool, const gpu::Dispatch& d) {
  switch (d.kernel) {
    case KernelId::KeyframeSlerp: {
      const KeyframeArgs a = keyframeArgs(d);
      cpufast::keyframeSlerp(pool, a.table, a.keys, a.t, a.out, d.count);
      return true;
    }
    case KernelId::DeskewKeyframes:
      if ((d.push.head.flags & iface::kFlagDeskewSpline) != 0) {
        // The SIMD spline de-skew (cpufast/spline.hpp).
        cpufast::deskewSpline(pool, static_cast<const float*>(d.arrays[iface::kBindingIn2].read),
                              gpu::params<KernelId::DeskewKeyframes>(d.push).keyCount,
                              static_cast<const float*>(d.arrays[iface::kBindingIn1].read),
                              static_cast<const float*>(d.arrays[iface::kBindingIn0].read),
                              static_cast<float*>(d.arrays[iface::kBindingOut].write), d.count, d.pointStride,
                              (d.push.head.flags & iface::kFlagRotateOnly) != 0);
        return true;
      }
      // The slerp form: a plain loop over the pool (the scalar reference per point, the very bits
      // of Backend::Cpu).
      cpufast::forRange(pool, d.count, [&](std::size_t b, std::size_t e) { deskewKeyframesRange(d, b, e); });
      return true;
    default: return runSplineFast(pool, d);  // spline_exec.cpp
  }
}

}  // namespace vkrot::engine
