// The quaternion kernels of the CPU fast path (slerp element-wise and along one arc, compose
// element-wise and with one right factor), compiled once per SIMD target by Highway's
// foreach_target and dispatched at run time.
#include <cstddef>
#include <cstring>
#include <type_traits>

#include "cpufast/cpufast.hpp"
#include "cpufast/kernel_args.hpp"

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "cpufast/quat_kernels.cpp"
#include "hwy/foreach_target.h"  // IWYU pragma: keep
// (Order matters: foreach_target re-includes this file once per target, then highway.h and the
// per-target headers.)
#include "hwy/highway.h"

#include "cpufast/math-inl.h"

HWY_BEFORE_NAMESPACE();
namespace vkrot::cpufast::HWY_NAMESPACE {
namespace {

struct Quats {
  VF x, y, z, w;
};

HWY_INLINE Quats LoadQuats(DF d, const float* HWY_RESTRICT p) {
  Quats q;
  LoadXyzw(d, p, q.x, q.y, q.z, q.w);
  return q;
}

HWY_INLINE void StoreQuats(DF d, const Quats& q, float* HWY_RESTRICT p) {
  StoreXyzw(d, q.x, q.y, q.z, q.w, p);
}

// Slerp weights without the reference's common factors. The reference's
// w0 = u sinc(u Omega) / sinc(Omega) equals sin(u Omega) / sin(Omega) (likewise w1 with t), and
// the result is normalised, so any positive factor common to both weights can go: here
// w0 = sin(u Omega) / Omega, w1 = sin(t Omega) / Omega (both sin(x) within 0.51 ULP, the same
// rounding of 1/Omega in both), and u and t themselves below Omega = 1e-30, where the sinc
// quotients are 1 to float precision (and where 1/Omega would overflow).
HWY_INLINE void SlerpWeights(DF d, VF omega, VF invOmega, MF tiny, VF t, VF& w0, VF& w1) {
  const VF u = hn::Set(d, 1.0f) - t;
  w0 = hn::IfThenElse(tiny, u, Sin(d, u * omega) * invOmega);
  w1 = hn::IfThenElse(tiny, t, Sin(d, t * omega) * invOmega);
}

// normalize(w0 a + w1 b).
HWY_INLINE Quats Blend(DF d, VF w0, const Quats& a, VF w1, const Quats& b) {
  Quats r{w0 * a.x + w1 * b.x, w0 * a.y + w1 * b.y, w0 * a.z + w1 * b.z, w0 * a.w + w1 * b.w};
  Normalize4(d, r.x, r.y, r.z, r.w);
  return r;
}

// kUnroll is how many vectors one call handles, stage by stage (see ForEachVectorUnrolled).
inline constexpr int kUnroll = 8;

// quat_slerp on K vectors: normalised endpoints, b flipped for the shortest path when dot < 0,
// Omega = 2 atan2(|b - a|, |b + a|), then the weights.
template <int K>
HWY_INLINE void SlerpVectors(DF d, bool shortest, const float* HWY_RESTRICT q0,
                             const float* HWY_RESTRICT q1, const float* HWY_RESTRICT tp,
                             float* HWY_RESTRICT out) {
  const std::size_t n = hn::Lanes(d);
  Quats a[K], b[K];
  VF t[K], omega[K], w0[K], w1[K];
  for (int k = 0; k < K; ++k) {
    a[k] = LoadQuats(d, q0 + 4 * n * k);
    b[k] = LoadQuats(d, q1 + 4 * n * k);
    t[k] = hn::LoadU(d, tp + n * k);
  }
  for (int k = 0; k < K; ++k) Normalize4(d, a[k].x, a[k].y, a[k].z, a[k].w);
  for (int k = 0; k < K; ++k) Normalize4(d, b[k].x, b[k].y, b[k].z, b[k].w);
  if (shortest) {
    for (int k = 0; k < K; ++k) {
      // b = -b where dot(a, b) < 0: flip the sign bits.
      const VF sign = hn::IfThenElseZero(
          Dot4(a[k].x, a[k].y, a[k].z, a[k].w, b[k].x, b[k].y, b[k].z, b[k].w) < hn::Zero(d),
          hn::Set(d, -0.0f));
      b[k] = {hn::Xor(b[k].x, sign), hn::Xor(b[k].y, sign), hn::Xor(b[k].z, sign),
              hn::Xor(b[k].w, sign)};
    }
  }
  for (int k = 0; k < K; ++k) {
    const VF dx = b[k].x - a[k].x, dy = b[k].y - a[k].y, dz = b[k].z - a[k].z, dw = b[k].w - a[k].w;
    const VF sx = b[k].x + a[k].x, sy = b[k].y + a[k].y, sz = b[k].z + a[k].z, sw = b[k].w + a[k].w;
    omega[k] =
        hn::Set(d, 2.0f) * Atan2NonNegative(d, hn::Sqrt(Dot4(dx, dy, dz, dw, dx, dy, dz, dw)),
                                            hn::Sqrt(Dot4(sx, sy, sz, sw, sx, sy, sz, sw)));
  }
  for (int k = 0; k < K; ++k) {
    SlerpWeights(d, omega[k], hn::Set(d, 1.0f) / omega[k], omega[k] < hn::Set(d, 1e-30f), t[k],
                 w0[k], w1[k]);
  }
  for (int k = 0; k < K; ++k) StoreQuats(d, Blend(d, w0[k], a[k], w1[k], b[k]), out + 4 * n * k);
}

}  // namespace

void SlerpEachRange(const SlerpEachArgs& a, std::size_t begin, std::size_t end) {
  const DF d;
  ForEachVectorUnrolled<kUnroll>(
      d, begin, end,
      [&](std::size_t i) VKROT_LAMBDA_INLINE {
        SlerpVectors<kUnroll>(d, a.shortest, a.q0 + 4 * i, a.q1 + 4 * i, a.t + i, a.out + 4 * i);
      },
      [&](std::size_t i) VKROT_LAMBDA_INLINE {
        SlerpVectors<1>(d, a.shortest, a.q0 + 4 * i, a.q1 + 4 * i, a.t + i, a.out + 4 * i);
      },
      [&](std::size_t i, std::size_t count) VKROT_LAMBDA_INLINE {
        alignas(64) float q0[4 * kMaxLanes] = {}, q1[4 * kMaxLanes] = {}, t[kMaxLanes] = {};
        alignas(64) float out[4 * kMaxLanes];
        std::memcpy(q0, a.q0 + 4 * i, 4 * count * sizeof(float));
        std::memcpy(q1, a.q1 + 4 * i, 4 * count * sizeof(float));
        std::memcpy(t, a.t + i, count * sizeof(float));
        SlerpVectors<1>(d, a.shortest, q0, q1, t, out);
        std::memcpy(a.out + 4 * i, out, 4 * count * sizeof(float));
      });
}

void SlerpArcRange(const SlerpArcArgs& a, std::size_t begin, std::size_t end) {
  const DF d;
  const std::size_t n = hn::Lanes(d);
  const Quats qa{hn::Set(d, a.a[0]), hn::Set(d, a.a[1]), hn::Set(d, a.a[2]), hn::Set(d, a.a[3])};
  const Quats qb{hn::Set(d, a.b[0]), hn::Set(d, a.b[1]), hn::Set(d, a.b[2]), hn::Set(d, a.b[3])};
  const VF omega = hn::Set(d, a.omega);
  const VF invOmega = hn::Set(d, 1.0f / a.omega);
  const MF tiny = omega < hn::Set(d, 1e-30f);
  const auto vectors = [&]<int K>(std::integral_constant<int, K>, const float* HWY_RESTRICT tp,
                                  float* HWY_RESTRICT out) VKROT_LAMBDA_INLINE {
    VF w0[K], w1[K];
    for (int k = 0; k < K; ++k)
      SlerpWeights(d, omega, invOmega, tiny, hn::LoadU(d, tp + n * k), w0[k], w1[k]);
    for (int k = 0; k < K; ++k) StoreQuats(d, Blend(d, w0[k], qa, w1[k], qb), out + 4 * n * k);
  };
  ForEachVectorUnrolled<kUnroll>(
      d, begin, end,
      [&](std::size_t i) VKROT_LAMBDA_INLINE {
        vectors(std::integral_constant<int, kUnroll>(), a.t + i, a.out + 4 * i);
      },
      [&](std::size_t i) VKROT_LAMBDA_INLINE {
        vectors(std::integral_constant<int, 1>(), a.t + i, a.out + 4 * i);
      },
      [&](std::size_t i, std::size_t count) VKROT_LAMBDA_INLINE {
        alignas(64) float t[kMaxLanes] = {}, out[4 * kMaxLanes];
        std::memcpy(t, a.t + i, count * sizeof(float));
        vectors(std::integral_constant<int, 1>(), t, out);
        std::memcpy(a.out + 4 * i, out, 4 * count * sizeof(float));
      });
}

namespace {

// multiply(a, b): c = a.xyz x b.xyz; (a.w b.xyz + b.w a.xyz + c, a.w b.w - dot3(a.xyz, b.xyz)).
HWY_INLINE void StoreProduct(DF d, const Quats& a, const Quats& b, float* HWY_RESTRICT out) {
  VF cx, cy, cz;
  Cross(a.x, a.y, a.z, b.x, b.y, b.z, cx, cy, cz);
  const Quats r{(a.w * b.x + b.w * a.x) + cx, (a.w * b.y + b.w * a.y) + cy,
                (a.w * b.z + b.w * a.z) + cz, a.w * b.w - Dot3(a.x, a.y, a.z, b.x, b.y, b.z)};
  StoreQuats(d, r, out);
}

}  // namespace

void ComposeEachRange(const ComposeArgs& a, std::size_t begin, std::size_t end) {
  const DF d;
  ForEachVector(
      d, begin, end,
      [&](std::size_t i) VKROT_LAMBDA_INLINE {
        StoreProduct(d, LoadQuats(d, a.a + 4 * i), LoadQuats(d, a.b + 4 * i), a.out + 4 * i);
      },
      [&](std::size_t i, std::size_t count) VKROT_LAMBDA_INLINE {
        alignas(64) float qa[4 * kMaxLanes] = {}, qb[4 * kMaxLanes] = {}, out[4 * kMaxLanes];
        std::memcpy(qa, a.a + 4 * i, 4 * count * sizeof(float));
        std::memcpy(qb, a.b + 4 * i, 4 * count * sizeof(float));
        StoreProduct(d, LoadQuats(d, qa), LoadQuats(d, qb), out);
        std::memcpy(a.out + 4 * i, out, 4 * count * sizeof(float));
      });
}

void ComposeRightRange(const ComposeArgs& a, std::size_t begin, std::size_t end) {
  const DF d;
  const Quats b{hn::Set(d, a.b[0]), hn::Set(d, a.b[1]), hn::Set(d, a.b[2]), hn::Set(d, a.b[3])};
  ForEachVector(
      d, begin, end,
      [&](std::size_t i)
          VKROT_LAMBDA_INLINE { StoreProduct(d, LoadQuats(d, a.a + 4 * i), b, a.out + 4 * i); },
      [&](std::size_t i, std::size_t count) VKROT_LAMBDA_INLINE {
        alignas(64) float qa[4 * kMaxLanes] = {}, out[4 * kMaxLanes];
        std::memcpy(qa, a.a + 4 * i, 4 * count * sizeof(float));
        StoreProduct(d, LoadQuats(d, qa), b, out);
        std::memcpy(a.out + 4 * i, out, 4 * count * sizeof(float));
      });
}

std::int64_t QuatDispatchedTarget() { return HWY_TARGET; }

}  // namespace vkrot::cpufast::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace vkrot::cpufast {

HWY_EXPORT(SlerpEachRange);
HWY_EXPORT(SlerpArcRange);
HWY_EXPORT(ComposeEachRange);
HWY_EXPORT(ComposeRightRange);
HWY_EXPORT(QuatDispatchedTarget);

std::int64_t detail::quatKernelsTarget() { return HWY_DYNAMIC_DISPATCH(QuatDispatchedTarget)(); }

void slerpEach(ThreadPool& pool, const glm::quat* q0, const glm::quat* q1, const float* t,
               glm::quat* out, std::size_t n, ref::SlerpPath path) {
  const SlerpEachArgs a{reinterpret_cast<const float*>(q0), reinterpret_cast<const float*>(q1), t,
                        reinterpret_cast<float*>(out), path == ref::SlerpPath::Shortest};
  forRange(pool, n, [&](std::size_t b, std::size_t e) {
    HWY_DYNAMIC_DISPATCH(SlerpEachRange)(a, b, e);
  });
}

void slerpArc(ThreadPool& pool, const ref::SlerpArc<float>& arc, const float* t, glm::quat* out,
              std::size_t n) {
  const SlerpArcArgs a{{arc.a.x, arc.a.y, arc.a.z, arc.a.w},
                       {arc.b.x, arc.b.y, arc.b.z, arc.b.w},
                       arc.omega,
                       t,
                       reinterpret_cast<float*>(out)};
  forRange(pool, n, [&](std::size_t b, std::size_t e) {
    HWY_DYNAMIC_DISPATCH(SlerpArcRange)(a, b, e);
  });
}

void slerpArcSerial(const ref::SlerpArc<float>& arc, const float* t, glm::quat* out, std::size_t n) {
  const SlerpArcArgs a{{arc.a.x, arc.a.y, arc.a.z, arc.a.w},
                       {arc.b.x, arc.b.y, arc.b.z, arc.b.w},
                       arc.omega,
                       t,
                       reinterpret_cast<float*>(out)};
  HWY_DYNAMIC_DISPATCH(SlerpArcRange)(a, 0, n);
}

void composeEach(ThreadPool& pool, const glm::quat* a, const glm::quat* b, glm::quat* out,
                 std::size_t n) {
  const ComposeArgs args{reinterpret_cast<const float*>(a), reinterpret_cast<const float*>(b),
                         reinterpret_cast<float*>(out)};
  forRange(pool, n, [&](std::size_t s, std::size_t e) {
    HWY_DYNAMIC_DISPATCH(ComposeEachRange)(args, s, e);
  });
}

void composeRight(ThreadPool& pool, const glm::quat* a, const glm::quat& b, glm::quat* out,
                  std::size_t n) {
  const ComposeArgs args{reinterpret_cast<const float*>(a), &b.x, reinterpret_cast<float*>(out)};
  forRange(pool, n, [&](std::size_t s, std::size_t e) {
    HWY_DYNAMIC_DISPATCH(ComposeRightRange)(args, s, e);
  });
}

}  // namespace vkrot::cpufast
#endif  // HWY_ONCE
