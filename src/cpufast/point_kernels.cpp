// The point kernels of the CPU fast path (rotate by one quaternion or one per point, Rodrigues
// with one axis-angle or one per point) for packed xyz and xyzw, compiled once per SIMD target
// by Highway's foreach_target and dispatched at run time.
#include <algorithm>
#include <cstddef>
#include <cstring>
#include <limits>

#include "cpufast/cpufast.hpp"
#include "cpufast/kernel_args.hpp"

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "cpufast/point_kernels.cpp"
#include "hwy/foreach_target.h"  // IWYU pragma: keep
// (Order matters: foreach_target re-includes this file once per target, then highway.h and the
// per-target headers.)
#include "hwy/highway.h"

#include "cpufast/math-inl.h"

HWY_BEFORE_NAMESPACE();
namespace vkrot::cpufast::HWY_NAMESPACE {
namespace {

// Points of a whole vector, deinterleaved (packed xyz: w is 0; xyzw: w kept for the store).
struct Points {
  VF x, y, z, w;
};

template <int kStride>
HWY_INLINE Points LoadPoints(DF d, const float* HWY_RESTRICT p) {
  Points r;
  if constexpr (kStride == 3) {
    LoadXyz(d, p, r.x, r.y, r.z);
    r.w = hn::Zero(d);
  } else {
    LoadXyzw(d, p, r.x, r.y, r.z, r.w);
  }
  return r;
}

template <int kStride>
HWY_INLINE void StorePoints(DF d, const Points& r, float* HWY_RESTRICT p) {
  if constexpr (kStride == 3) {
    StoreXyz(d, r.x, r.y, r.z, p);
  } else {
    StoreXyzw(d, r.x, r.y, r.z, r.w, p);
  }
}

// The rotation formula of rotate and rotateUnit, in place: t = k (v x p); p + w t + v x t, with
// k = 2 / |q|^2 (rotate; q scaled into range first) or 2 (rotateUnit).
HWY_INLINE void RotateScaled(VF vx, VF vy, VF vz, VF w, VF k, Points& p) {
  VF cx, cy, cz, ux, uy, uz;
  Cross(vx, vy, vz, p.x, p.y, p.z, cx, cy, cz);
  const VF tx = cx * k, ty = cy * k, tz = cz * k;
  Cross(vx, vy, vz, tx, ty, tz, ux, uy, uz);
  p.x = (p.x + tx * w) + ux;
  p.y = (p.y + ty * w) + uy;
  p.z = (p.z + tz * w) + uz;
}

// rotateUnit(q, p) for a unit quaternion (v, w), in place.
HWY_INLINE void RotateUnit(DF d, VF vx, VF vy, VF vz, VF w, Points& p) {
  RotateScaled(vx, vy, vz, w, hn::Set(d, 2.0f), p);
}

// Runs compute(in, aux, out) (one vector of points; aux: one xyzw quadruple per point, or null)
// over [begin, end) of a point array, the last partial vector through zero-padded buffers.
template <int kStride, class Compute>
HWY_INLINE void PointLoop(DF d, const PointArgs& a, const float* aux, std::size_t begin,
                          std::size_t end, const Compute& compute) {
  ForEachVector(
      d, begin, end,
      [&](std::size_t i) VKROT_LAMBDA_INLINE {
        compute(a.in + kStride * i, aux ? aux + 4 * i : nullptr, a.out + kStride * i);
      },
      [&](std::size_t i, std::size_t count) VKROT_LAMBDA_INLINE {
        alignas(64) float in[4 * kMaxLanes] = {}, extra[4 * kMaxLanes] = {}, out[4 * kMaxLanes];
        std::memcpy(in, a.in + kStride * i, kStride * count * sizeof(float));
        if (aux) std::memcpy(extra, aux + 4 * i, 4 * count * sizeof(float));
        compute(in, aux ? extra : nullptr, out);
        std::memcpy(a.out + kStride * i, out, kStride * count * sizeof(float));
      });
}

template <int kStride>
void RotateUnitImpl(const RotateUnitArgs& a, std::size_t begin, std::size_t end) {
  const DF d;
  const VF vx = hn::Set(d, a.qx), vy = hn::Set(d, a.qy), vz = hn::Set(d, a.qz),
           w = hn::Set(d, a.qw);
  PointLoop<kStride>(d, a.points, nullptr, begin, end,
                     [&](const float* HWY_RESTRICT in, const float*, float* HWY_RESTRICT out)
                         VKROT_LAMBDA_INLINE {
                           Points p = LoadPoints<kStride>(d, in);
                           RotateUnit(d, vx, vy, vz, w, p);
                           StorePoints<kStride>(d, p, out);
                         });
}

// transformRigid: rotateUnit(q, p) + t.
template <int kStride>
void TransformRigidImpl(const TransformRigidArgs& a, std::size_t begin, std::size_t end) {
  const DF d;
  const VF vx = hn::Set(d, a.qx), vy = hn::Set(d, a.qy), vz = hn::Set(d, a.qz),
           w = hn::Set(d, a.qw);
  const VF ox = hn::Set(d, a.tx), oy = hn::Set(d, a.ty), oz = hn::Set(d, a.tz);
  PointLoop<kStride>(d, a.points, nullptr, begin, end,
                     [&](const float* HWY_RESTRICT in, const float*, float* HWY_RESTRICT out)
                         VKROT_LAMBDA_INLINE {
                           Points p = LoadPoints<kStride>(d, in);
                           RotateUnit(d, vx, vy, vz, w, p);
                           p.x = p.x + ox;
                           p.y = p.y + oy;
                           p.z = p.z + oz;
                           StorePoints<kStride>(d, p, out);
                         });
}

// The de-skew's second half: each point rotated by its own unit quaternion (rotateUnit, no
// normalisation), then translated by t0 + tau dt (deskewPoint's add3(t0, scaled(dt, tau))).
// a.quats and a.tau are indexed from `begin` (the caller computes the rotations per range).
template <int kStride>
void DeskewImpl(const DeskewArgs& a, std::size_t begin, std::size_t end) {
  const DF d;
  const VF t0x = hn::Set(d, a.t0[0]), t0y = hn::Set(d, a.t0[1]), t0z = hn::Set(d, a.t0[2]);
  const VF dtx = hn::Set(d, a.dt[0]), dty = hn::Set(d, a.dt[1]), dtz = hn::Set(d, a.dt[2]);
  const auto compute = [&](const float* HWY_RESTRICT in, const float* HWY_RESTRICT quats,
                           const float* HWY_RESTRICT tau, float* HWY_RESTRICT out)
                           VKROT_LAMBDA_INLINE {
                             Points p = LoadPoints<kStride>(d, in);
                             VF vx, vy, vz, w;
                             LoadXyzw(d, quats, vx, vy, vz, w);
                             RotateUnit(d, vx, vy, vz, w, p);
                             if (!a.rotateOnly) {
                               const VF u = hn::LoadU(d, tau);
                               p.x = p.x + (t0x + dtx * u);
                               p.y = p.y + (t0y + dty * u);
                               p.z = p.z + (t0z + dtz * u);
                             }
                             StorePoints<kStride>(d, p, out);
                           };
  ForEachVector(
      d, begin, end,
      [&](std::size_t i) VKROT_LAMBDA_INLINE {
        compute(a.points.in + kStride * i, a.quats + 4 * (i - begin), a.tau + (i - begin),
                a.points.out + kStride * i);
      },
      [&](std::size_t i, std::size_t count) VKROT_LAMBDA_INLINE {
        alignas(64) float in[4 * kMaxLanes] = {}, q[4 * kMaxLanes] = {}, tau[kMaxLanes] = {};
        alignas(64) float out[4 * kMaxLanes];
        std::memcpy(in, a.points.in + kStride * i, kStride * count * sizeof(float));
        std::memcpy(q, a.quats + 4 * (i - begin), 4 * count * sizeof(float));
        std::memcpy(tau, a.tau + (i - begin), count * sizeof(float));
        compute(in, q, tau, out);
        std::memcpy(a.points.out + kStride * i, out, kStride * count * sizeof(float));
      });
}

template <int kStride>
void RotateEachImpl(const RotateEachArgs& a, std::size_t begin, std::size_t end) {
  const DF d;
  const VF two = hn::Set(d, 2.0f);
  PointLoop<kStride>(d, a.points, a.quats, begin, end,
                     [&](const float* HWY_RESTRICT in, const float* HWY_RESTRICT quats,
                         float* HWY_RESTRICT out) VKROT_LAMBDA_INLINE {
                       Points p = LoadPoints<kStride>(d, in);
                       VF sx, sy, sz, sw;
                       LoadXyzw(d, quats, sx, sy, sz, sw);
                       // rotate: s = q safeScale(q); t = (2 / dot4(s, s)) (s.xyz x p); p + s.w t +
                       // s.xyz x t.
                       const VF k = two / SafeScaled4(d, sx, sy, sz, sw);  // scales s first
                       RotateScaled(sx, sy, sz, sw, k, p);
                       StorePoints<kStride>(d, p, out);
                     });
}

// rodriguesRotate(k, c, s, omc, p) = (p c + (k x p) s) + k (dot3(k, p) omc).
HWY_INLINE void Rodrigues(VF kx, VF ky, VF kz, VF c, VF s, VF omc, Points& p) {
  VF cx, cy, cz;
  Cross(kx, ky, kz, p.x, p.y, p.z, cx, cy, cz);
  const VF f = Dot3(kx, ky, kz, p.x, p.y, p.z) * omc;
  p.x = (p.x * c + cx * s) + kx * f;
  p.y = (p.y * c + cy * s) + ky * f;
  p.z = (p.z * c + cz * s) + kz * f;
}

template <int kStride>
void RodriguesImpl(const RodriguesArgs& a, std::size_t begin, std::size_t end) {
  const DF d;
  const VF kx = hn::Set(d, a.kx), ky = hn::Set(d, a.ky), kz = hn::Set(d, a.kz);
  const VF c = hn::Set(d, a.c), s = hn::Set(d, a.s), omc = hn::Set(d, a.omc);
  PointLoop<kStride>(d, a.points, nullptr, begin, end,
                     [&](const float* HWY_RESTRICT in, const float*, float* HWY_RESTRICT out)
                         VKROT_LAMBDA_INLINE {
                           Points p = LoadPoints<kStride>(d, in);
                           Rodrigues(kx, ky, kz, c, s, omc, p);
                           StorePoints<kStride>(d, p, out);
                         });
}

template <int kStride>
void RodriguesEachImpl(const RodriguesEachArgs& a, std::size_t begin, std::size_t end) {
  const DF d;
  const VF zero = hn::Zero(d);
  const VF nan = hn::Set(d, std::numeric_limits<float>::quiet_NaN());
  PointLoop<kStride>(d, a.points, a.axisAngles, begin, end,
                     [&](const float* HWY_RESTRICT in, const float* HWY_RESTRICT aa,
                         float* HWY_RESTRICT out) VKROT_LAMBDA_INLINE {
                       const Points p0 = LoadPoints<kStride>(d, in);
                       VF ax, ay, az, angle;
                       LoadXyzw(d, aa, ax, ay, az, angle);
                       // rodriguesRotate(axis, angle, p): k = a / |a| with a = axis
                       // safeScale(axis); a zero axis gives p for angle 0 and NaN otherwise (the
                       // general path's 0 * Inf gives that NaN).
                       const MF zeroAxis = hn::And(hn::And(ax == zero, ay == zero), az == zero);
                       const VF n = hn::Sqrt(SafeScaled3(d, ax, ay, az));
                       const VF kx = ax / n, ky = ay / n, kz = az / n;
                       VF s, c, omc;
                       SinCosOmc(d, angle, s, c, omc);
                       Points p = p0;
                       Rodrigues(kx, ky, kz, c, s, omc, p);
                       if (HWY_UNLIKELY(!hn::AllFalse(d, zeroAxis))) {
                         const MF keep = hn::And(zeroAxis, angle == zero);
                         p.x = hn::IfThenElse(keep, p0.x, hn::IfThenElse(zeroAxis, nan, p.x));
                         p.y = hn::IfThenElse(keep, p0.y, hn::IfThenElse(zeroAxis, nan, p.y));
                         p.z = hn::IfThenElse(keep, p0.z, hn::IfThenElse(zeroAxis, nan, p.z));
                       }
                       StorePoints<kStride>(d, p, out);
                     });
}

}  // namespace

void RotateUnitRange(const RotateUnitArgs& a, std::size_t begin, std::size_t end) {
  a.points.stride == 3 ? RotateUnitImpl<3>(a, begin, end) : RotateUnitImpl<4>(a, begin, end);
}
void TransformRigidRange(const TransformRigidArgs& a, std::size_t begin, std::size_t end) {
  a.points.stride == 3 ? TransformRigidImpl<3>(a, begin, end)
                       : TransformRigidImpl<4>(a, begin, end);
}
void DeskewRange(const DeskewArgs& a, std::size_t begin, std::size_t end) {
  a.points.stride == 3 ? DeskewImpl<3>(a, begin, end) : DeskewImpl<4>(a, begin, end);
}
void RotateEachRange(const RotateEachArgs& a, std::size_t begin, std::size_t end) {
  a.points.stride == 3 ? RotateEachImpl<3>(a, begin, end) : RotateEachImpl<4>(a, begin, end);
}
void RodriguesRange(const RodriguesArgs& a, std::size_t begin, std::size_t end) {
  a.points.stride == 3 ? RodriguesImpl<3>(a, begin, end) : RodriguesImpl<4>(a, begin, end);
}
void RodriguesEachRange(const RodriguesEachArgs& a, std::size_t begin, std::size_t end) {
  a.points.stride == 3 ? RodriguesEachImpl<3>(a, begin, end) : RodriguesEachImpl<4>(a, begin, end);
}
std::int64_t DispatchedTarget() {
  return HWY_TARGET;
}

}  // namespace vkrot::cpufast::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace vkrot::cpufast {

HWY_EXPORT(RotateUnitRange);
HWY_EXPORT(TransformRigidRange);
HWY_EXPORT(DeskewRange);
HWY_EXPORT(RotateEachRange);
HWY_EXPORT(RodriguesRange);
HWY_EXPORT(RodriguesEachRange);
HWY_EXPORT(DispatchedTarget);

void rotateUnit(ThreadPool& pool, const glm::quat& unit, const float* in, float* out, std::size_t n,
                std::uint32_t stride) {
  const RotateUnitArgs a{{in, out, stride}, unit.x, unit.y, unit.z, unit.w};
  forRange(pool, n, [&](std::size_t b, std::size_t e) {
    HWY_DYNAMIC_DISPATCH(RotateUnitRange)(a, b, e);
  });
}

void transformRigid(ThreadPool& pool, const glm::quat& unit, const glm::vec3& t, const float* in,
                    float* out, std::size_t n, std::uint32_t stride) {
  const TransformRigidArgs a{{in, out, stride}, unit.x, unit.y, unit.z, unit.w, t.x, t.y, t.z};
  forRange(pool, n, [&](std::size_t b, std::size_t e) {
    HWY_DYNAMIC_DISPATCH(TransformRigidRange)(a, b, e);
  });
}

void deskew(ThreadPool& pool, const ref::SlerpArc<float>& arc, const glm::vec3& t0,
            const glm::vec3& dt, const float* tau, bool rotateOnly, const float* in, float* out,
            std::size_t n, std::uint32_t stride) {
  // Per block of points: their slerped rotations into a buffer on the stack (hot in L1), then
  // the points.
  constexpr std::size_t kBlock = 1024;
  forRange(pool, n, [&](std::size_t b, std::size_t e) {
    alignas(64) glm::quat q[kBlock];
    for (std::size_t s = b; s < e; s += kBlock) {
      const std::size_t m = std::min(kBlock, e - s);
      slerpArcSerial(arc, tau + s, q, m);
      const DeskewArgs a{{in, out, stride}, reinterpret_cast<const float*>(q), tau + s,
                         {t0.x, t0.y, t0.z}, {dt.x, dt.y, dt.z}, rotateOnly};
      HWY_DYNAMIC_DISPATCH(DeskewRange)(a, s, s + m);
    }
  });
}

void rotateEach(ThreadPool& pool, const glm::quat* q, const float* in, float* out, std::size_t n,
                std::uint32_t stride) {
  const RotateEachArgs a{{in, out, stride}, reinterpret_cast<const float*>(q)};
  forRange(pool, n, [&](std::size_t b, std::size_t e) {
    HWY_DYNAMIC_DISPATCH(RotateEachRange)(a, b, e);
  });
}

void rodrigues(ThreadPool& pool, const glm::vec3& k, float c, float s, float omc, const float* in,
               float* out, std::size_t n, std::uint32_t stride) {
  const RodriguesArgs a{{in, out, stride}, k.x, k.y, k.z, c, s, omc};
  forRange(pool, n, [&](std::size_t b, std::size_t e) {
    HWY_DYNAMIC_DISPATCH(RodriguesRange)(a, b, e);
  });
}

void rodriguesEach(ThreadPool& pool, const glm::vec4* axisAngle, const float* in, float* out,
                   std::size_t n, std::uint32_t stride) {
  const RodriguesEachArgs a{{in, out, stride}, reinterpret_cast<const float*>(axisAngle)};
  forRange(pool, n, [&](std::size_t b, std::size_t e) {
    HWY_DYNAMIC_DISPATCH(RodriguesEachRange)(a, b, e);
  });
}

const char* targetName() {
  return hwy::TargetName(HWY_DYNAMIC_DISPATCH(DispatchedTarget)());
}

std::int64_t compiledTargets() { return HWY_TARGETS; }

DispatchedTargets dispatchedTargets() {
  return {HWY_DYNAMIC_DISPATCH(DispatchedTarget)(), detail::quatKernelsTarget(),
          detail::streamTarget(), detail::splineKernelsTarget()};
}

const char* instructionSet() {
  switch (HWY_DYNAMIC_DISPATCH(DispatchedTarget)()) {
#if HWY_ARCH_X86
    case HWY_AVX3_DL:
    case HWY_AVX3: return "AVX-512";
    case HWY_AVX2: return "AVX2";
    case HWY_SSE4: return "SSE4";
    case HWY_SSSE3: return "SSSE3";
    case HWY_EMU128: return "SSE2";
    // The x86-64 baseline: one lane at a time (GCC < 12.3 makes Highway use SCALAR, not EMU128).
    case HWY_SCALAR: return "scalar SSE2";
#endif
    default: return targetName();
  }
}

}  // namespace vkrot::cpufast
#endif  // HWY_ONCE
