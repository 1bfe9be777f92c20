// The CPU fast path's conversion loops (cpufast/convert_simd.hpp), compiled once per SIMD target
// by Highway's foreach_target and dispatched at run time. Every loop works on one vector per
// component (the interleaved layouts come apart with math-inl.h's and convert-inl.h's shuffles).
// The loops take the reference's method (vkrot/reference_convert.hpp) with fewer operations:
// one normalisation where it has two, a reciprocal and products where it divides several
// components by the same value, an atan2 with one division; so the results are within the
// bounds vkrot/convert.hpp states (tests/convert_fast_test.cpp, convert_ops_test.cpp) rather
// than the reference's bits. Only IEEE-rounded operations, so every target gives the same bits.
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "cpufast/convert_simd.hpp"
#include "vkrot/reference_convert.hpp"

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "cpufast/convert_simd.cpp"
#include "hwy/foreach_target.h"  // IWYU pragma: keep
#include "hwy/highway.h"
#include "hwy/cache_control.h"

#include "cpufast/convert-inl.h"
#include "cpufast/math-inl.h"

#ifndef VKROT_CPUFAST_CONVERT_SIMD_ARGS_
#define VKROT_CPUFAST_CONVERT_SIMD_ARGS_
namespace vkrot::cpufast {
// One call's arguments, shared by the per-target code and the dispatching wrapper.
struct ConvertSimdArgs {
  const float* in;
  float* out;           // uint32 flags for the gimbal-lock output, written as their bits
  bool wxyzIn, wxyzOut;  // quaternion component order
  float inScale, outScale;  // degrees -> radians in, radians -> degrees out (or 1)
  // Euler: the sequence's axes, and eulerFromQuat's i, j, k and sign
  int axes[3];
  bool intrinsic, proper, flagsOnly;
  int i, j, k;
  float sign;
  bool stream;  // non-temporal stores for the whole vectors
};
}  // namespace vkrot::cpufast
#endif

HWY_BEFORE_NAMESPACE();
namespace vkrot::cpufast::HWY_NAMESPACE {
namespace {

using conv::Quat4;

// How far ahead RunRange prefetches the input: 4 KiB.
inline constexpr std::size_t kPrefetchFloats = 1024;

// Runs block(in, out) (one vector of elements, kIn floats each in, kOut out, unaligned) over
// [begin, end). Partial vectors (the tail, and with streaming the elements before the output's
// first 64-byte boundary) run the same code on a copy padded with zeros, so every element gets
// the same bits wherever it sits and whatever the stores. The input is prefetched
// kPrefetchFloats ahead (one per input vector; matrix -> quat's 36-byte elements were read-bound).
template <std::size_t kIn, std::size_t kOut, class Block>
HWY_INLINE void RunRange(DF d, const ConvertSimdArgs& a, std::size_t begin, std::size_t end,
                         const Block& block) {
  const std::size_t n = hn::Lanes(d);
  const auto partial = [&](std::size_t i, std::size_t count) VKROT_LAMBDA_INLINE {
    alignas(64) float src[kIn * kMaxLanes] = {};
    alignas(64) float dst[kOut * kMaxLanes];
    std::memcpy(src, a.in + kIn * i, kIn * count * sizeof(float));
    block(src, dst);
    std::memcpy(a.out + kOut * i, dst, kOut * count * sizeof(float));
  };
  std::size_t i = begin;
  std::size_t peel = 0;
  bool stream = a.stream;
  if (stream) {
    while (peel < n && (reinterpret_cast<std::uintptr_t>(a.out + kOut * (begin + peel)) & 63u) != 0) ++peel;
    stream = peel < n;
  }
  if (!stream) {
    for (; i + n <= end; i += n) {
      VKROT_UNROLL
      for (std::size_t v = 0; v < kIn; ++v) hwy::Prefetch(a.in + kIn * i + kPrefetchFloats + n * v);
      block(a.in + kIn * i, a.out + kOut * i);
    }
  } else {
    if (peel > 0) {
      const std::size_t count = peel < end - begin ? peel : end - begin;
      partial(i, count);
      i += count;
    }
    alignas(64) float dst[kOut * kMaxLanes];
    for (; i + n <= end; i += n) {
      VKROT_UNROLL
      for (std::size_t v = 0; v < kIn; ++v) hwy::Prefetch(a.in + kIn * i + kPrefetchFloats + n * v);
      block(a.in + kIn * i, dst);
      float* HWY_RESTRICT o = a.out + kOut * i;
      VKROT_UNROLL
      for (std::size_t v = 0; v < kOut; ++v) hn::Stream(hn::Load(d, dst + n * v), d, o + n * v);
    }
  }
  if (i < end) partial(i, end - i);
  if (stream) hwy::FlushStream();
}

HWY_INLINE Quat4 LoadQuat(DF d, bool wxyz, const float* HWY_RESTRICT p) {
  VF c0, c1, c2, c3;
  LoadXyzw(d, p, c0, c1, c2, c3);
  return wxyz ? Quat4{c1, c2, c3, c0} : Quat4{c0, c1, c2, c3};
}

HWY_INLINE void StoreQuat(DF d, bool wxyz, const Quat4& q, float* HWY_RESTRICT p) {
  if (wxyz) {
    StoreXyzw(d, q.w, q.x, q.y, q.z, p);
  } else {
    StoreXyzw(d, q.x, q.y, q.z, q.w, p);
  }
}

}  // namespace

// ref::matrixRowMajor's matrix of q/|q| as the matrix of q with the factor s = 2/|q|^2 (one
// division; the reference normalises q first: a square root and four divisions).
void QuatToMatrixRange(const ConvertSimdArgs& a, std::size_t begin, std::size_t end) {
  const DF d;
  const VF one = hn::Set(d, 1.0f), two = hn::Set(d, 2.0f);
  RunRange<4, 9>(d, a, begin, end, [&](const float* HWY_RESTRICT in, float* HWY_RESTRICT out) VKROT_LAMBDA_INLINE {
    const Quat4 q = LoadQuat(d, a.wxyzIn, in);
    const VF x = q.x, y = q.y, z = q.z, w = q.w;
    const VF xx = x * x, yy = y * y, zz = z * z;
    const VF s = two / (((xx + yy) + zz) + w * w);
    const VF m[9] = {one - s * (yy + zz),  s * (x * y - w * z), s * (x * z + w * y),
                     s * (x * y + w * z),  one - s * (xx + zz), s * (y * z - w * x),
                     s * (x * z - w * y),  s * (y * z + w * x), one - s * (xx + yy)};
    conv::Store9(d, m, out);
  });
}

namespace {

// ref::quatFromMatrixProjected's method on one vector of matrices: scaled by the largest entry
// and the RMS column length (for the lanes not orthonormal as given), three Newton–Schulz steps
// (for the lanes not orthonormal after that),
// Shepperd's case of the largest component chosen by masks (one square root and one division,
// the cases' numerators selected), w >= 0, normalised once.
HWY_INLINE Quat4 QuatOfMatrix(DF d, const VF (&m)[9]) {
  const VF half = hn::Set(d, 0.5f), threeHalves = hn::Set(d, 1.5f), zero = hn::Zero(d);
  const VF tol = hn::Set(d, float(ref::kOrthonormalEps) * 1.1920928955078125e-7f);
  // X^T X into p (symmetric: the products commute, so p[c][r] == p[r][c]) and the lanes
  // orthonormal to float precision (every entry of X^T X - I within ref::kOrthonormalEps eps)
  const auto gram = [&](const VF (&x)[3][3], VF (&p)[3][3]) VKROT_LAMBDA_INLINE {
    MF off = hn::Ne(zero, zero);
    VKROT_UNROLL
    for (int r = 0; r < 3; ++r)
      VKROT_UNROLL
      for (int c = r; c < 3; ++c) {
        p[r][c] = (x[0][r] * x[0][c] + x[1][r] * x[1][c]) + x[2][r] * x[2][c];
        p[c][r] = p[r][c];
        const VF dev = hn::Abs(r == c ? p[r][c] - hn::Set(d, 1.0f) : p[r][c] - zero);
        off = hn::Or(off, hn::Not(dev <= tol));
      }
    return hn::Not(off);
  };
  // Lanes orthonormal as given (rounded rotation matrices are) are read as they are: the
  // reference's rescaling and projection would move them by rounding only. A vector with other
  // lanes rescales those (by the largest entry, then the RMS column length) and checks again;
  // the lanes orthonormal then keep X, and the rest take the steps.
  VF x[3][3], p[3][3];
  VKROT_UNROLL
  for (int r = 0; r < 3; ++r)
    VKROT_UNROLL
    for (int c = 0; c < 3; ++c) x[r][c] = m[3 * r + c];
  MF orthonormal = gram(x, p);
  if (!hn::AllTrue(d, orthonormal)) {
    VF big = zero;
    VKROT_UNROLL
    for (int r = 0; r < 3; ++r) {
      big = hn::Max(big, hn::Max(hn::Abs(m[3 * r]), hn::Max(hn::Abs(m[3 * r + 1]), hn::Abs(m[3 * r + 2]))));
    }
    const VF invBig = hn::Set(d, 1.0f) / big;
    VF y[3][3];
    VF sum = zero;
    VKROT_UNROLL
    for (int r = 0; r < 3; ++r)
      VKROT_UNROLL
      for (int c = 0; c < 3; ++c) {
        y[r][c] = m[3 * r + c] * invBig;
        sum = sum + y[r][c] * y[r][c];
      }
    const VF inv = hn::Set(d, 1.0f) / hn::Sqrt(sum * hn::Set(d, 1.0f / 3.0f));
    VKROT_UNROLL
    for (auto& row : y)
      VKROT_UNROLL
      for (VF& e : row) e = e * inv;
    VF py[3][3];
    const MF scaled = gram(y, py);
    VKROT_UNROLL
    for (int r = 0; r < 3; ++r)
      VKROT_UNROLL
      for (int c = 0; c < 3; ++c) {
        x[r][c] = hn::IfThenElse(orthonormal, x[r][c], y[r][c]);
        p[r][c] = hn::IfThenElse(orthonormal, p[r][c], py[r][c]);
      }
    orthonormal = hn::Or(orthonormal, scaled);
  }
  if (!hn::AllTrue(d, orthonormal)) {
    VF x0[3][3];
    VKROT_UNROLL
    for (int r = 0; r < 3; ++r)
      VKROT_UNROLL
      for (int c = 0; c < 3; ++c) x0[r][c] = x[r][c];
    VKROT_UNROLL
    for (int step = 0; step < 3; ++step) {
      VF g[3][3];  // 1.5 I - 0.5 X^T X
      VKROT_UNROLL
      for (int r = 0; r < 3; ++r)
        VKROT_UNROLL
        for (int c = r; c < 3; ++c) {
          const VF pp =
              step == 0 ? p[r][c] : (x[0][r] * x[0][c] + x[1][r] * x[1][c]) + x[2][r] * x[2][c];
          g[r][c] = (r == c ? threeHalves : zero) - half * pp;
          g[c][r] = g[r][c];
        }
      VF y[3][3];
      VKROT_UNROLL
      for (int r = 0; r < 3; ++r)
        VKROT_UNROLL
        for (int c = 0; c < 3; ++c) {
          y[r][c] = (x[r][0] * g[0][c] + x[r][1] * g[1][c]) + x[r][2] * g[2][c];
        }
      VKROT_UNROLL
      for (int r = 0; r < 3; ++r)
        VKROT_UNROLL
        for (int c = 0; c < 3; ++c) x[r][c] = y[r][c];
    }
    VKROT_UNROLL
    for (int r = 0; r < 3; ++r)
      VKROT_UNROLL
      for (int c = 0; c < 3; ++c) x[r][c] = hn::IfThenElse(orthonormal, x0[r][c], x[r][c]);
  }
  const VF one = hn::Set(d, 1.0f);
  const VF t = (x[0][0] + x[1][1]) + x[2][2];
  const MF c0 = hn::And(hn::And(t >= x[0][0], t >= x[1][1]), t >= x[2][2]);
  const MF c1 = hn::AndNot(c0, hn::And(x[0][0] >= x[1][1], x[0][0] >= x[2][2]));
  const MF c2 = hn::AndNot(hn::Or(c0, c1), x[1][1] >= x[2][2]);
  const MF c3 = hn::Not(hn::Or(hn::Or(c0, c1), c2));
  const VF arg0 = one + t;
  const VF arg1 = ((one + x[0][0]) - x[1][1]) - x[2][2];
  const VF arg2 = ((one + x[1][1]) - x[0][0]) - x[2][2];
  const VF arg3 = ((one + x[2][2]) - x[0][0]) - x[1][1];
  const VF arg = hn::IfThenElse(c0, arg0, hn::IfThenElse(c1, arg1, hn::IfThenElse(c2, arg2, arg3)));
  // s = 2 sqrt(arg): the case's component s/4, the others numerator/s, as products
  const VF root = hn::Sqrt(arg);
  const VF quarter = hn::Set(d, 0.5f) * root;
  const VF invS = hn::Set(d, 0.5f) / root;
  const VF d21 = x[2][1] - x[1][2], d02 = x[0][2] - x[2][0], d10 = x[1][0] - x[0][1];
  const VF s01 = x[0][1] + x[1][0], s02 = x[0][2] + x[2][0], s12 = x[1][2] + x[2][1];
  // numerators of x, y, z, w per case (the case's own component is 0.25 s instead)
  const auto pick = [&](VF v0, VF v1, VF v2, VF v3) VKROT_LAMBDA_INLINE {
    return hn::IfThenElse(c0, v0, hn::IfThenElse(c1, v1, hn::IfThenElse(c2, v2, v3)));
  };
  Quat4 q{pick(d21, one, s01, s02) * invS, pick(d02, s01, one, s12) * invS, pick(d10, s02, s12, one) * invS,
          pick(one, d21, d02, d10) * invS};
  q.x = hn::IfThenElse(c1, quarter, q.x);
  q.y = hn::IfThenElse(c2, quarter, q.y);
  q.z = hn::IfThenElse(c3, quarter, q.z);
  q.w = hn::IfThenElse(c0, quarter, q.w);
  const VF flip = hn::IfThenElseZero(q.w < zero, hn::Set(d, -0.0f));
  q = {hn::Xor(q.x, flip), hn::Xor(q.y, flip), hn::Xor(q.z, flip), hn::Xor(q.w, flip)};
  // one normalisation (the reference has this one and the quaternion output's)
  conv::NormalizeReciprocal(d, q.x, q.y, q.z, q.w);
  return q;
}

}  // namespace

// quatFromMatrixProjected (whose normalisation stands for the quaternion output's too).
void MatrixToQuatRange(const ConvertSimdArgs& a, std::size_t begin, std::size_t end) {
  const DF d;
  RunRange<9, 4>(d, a, begin, end, [&](const float* HWY_RESTRICT in, float* HWY_RESTRICT out) VKROT_LAMBDA_INLINE {
    VF m[9];
    conv::Load9(d, in, m);
    StoreQuat(d, a.wxyzOut, QuatOfMatrix(d, m), out);
  });
}

namespace {

// ref::eulerFromQuat's method on one vector: the angles in the sequence's order (times outScale)
// and the gimbal-lock mask (kFlagsOnly: the mask alone). q is not normalised: the angles and the
// lock test (hcd <= eps hab) depend on its direction only, up to rounding, so a lane's flag is
// the reference's except where hcd/hab is within a few ULP of eps. For |q| within the range the
// reference's own normalisation needs (|q|^2 a normal float) the results are those of q/|q|;
// a zero quaternion gives NaN angles and flag 0, as in the reference.
template <bool kFlagsOnly>
HWY_INLINE void EulerOfQuat(DF d, const ConvertSimdArgs& a, Quat4 q, VF& e0, VF& e1, VF& e2, MF& locked) {
  // q's component i, picked by branches on the call's constant (an array indexed at run time
  // would go through the stack)
  const auto comp = [&](int i) VKROT_LAMBDA_INLINE { return i == 0 ? q.x : (i == 1 ? q.y : q.z); };
  const VF vi = comp(a.i), vj = comp(a.j), vk = comp(a.k);
  const VF sign = hn::Set(d, a.sign);
  VF qa, qb, qc, qd;
  if (a.proper) {
    qa = q.w, qb = vi, qc = vj, qd = sign * vk;
  } else {
    qa = q.w - vj, qb = vi + sign * vk, qc = vj + q.w, qd = sign * vk - vi;
  }
  VF hab = hn::Sqrt(qa * qa + qb * qb);
  VF hcd = hn::Sqrt(qc * qc + qd * qd);
  // the zero quaternion: NaN, as the reference's q/|q| gives
  const MF zeroQ = hn::Eq(hab + hcd, hn::Zero(d));
  hab = hn::IfThenElse(zeroQ, hn::NaN(d), hab);
  hcd = hn::IfThenElse(zeroQ, hn::NaN(d), hcd);
  const VF eps = hn::Set(d, 1.1920928955078125e-7f);
  const MF atZero = hcd <= eps * hab;
  const MF atPi = hn::AndNot(atZero, hab <= eps * hcd);
  locked = hn::Or(atZero, atPi);
  if constexpr (kFlagsOnly) return;
  const VF halfSum = conv::Atan2FullFast(d, qb, qa);
  const VF halfDiff = conv::Atan2FullFast(d, qd, qc);
  const VF zero = hn::Zero(d), two = hn::Set(d, 2.0f), pi = hn::Set(d, 3.14159265358979323846f);
  const VF sum2 = two * halfSum;
  const VF diff2 = a.intrinsic ? two * halfDiff : hn::Set(d, -2.0f) * halfDiff;
  VF middle = hn::IfThenElse(atZero, zero,
                             hn::IfThenElse(atPi, pi, two * conv::Atan2NonNegativeFast(d, hcd, hab)));
  const VF lockedAngle = hn::IfThenElse(atZero, sum2, diff2);
  VF first = hn::IfThenElse(locked, a.intrinsic ? zero : lockedAngle, halfSum - halfDiff);
  VF last = hn::IfThenElse(locked, a.intrinsic ? lockedAngle : zero, halfSum + halfDiff);
  if (!a.proper) {
    last = last * sign;
    middle = middle - hn::Set(d, 3.14159265358979323846f / 2.0f);
  }
  first = hn::IfThenElse(zeroQ, hn::NaN(d), conv::WrapRef(d, first));
  last = hn::IfThenElse(zeroQ, hn::NaN(d), conv::WrapRef(d, last));
  const VF scale = hn::Set(d, a.outScale);
  e0 = (a.intrinsic ? last : first) * scale;
  e1 = middle * scale;
  e2 = (a.intrinsic ? first : last) * scale;
}

}  // namespace

// eulerFromQuat (angles, or with flagsOnly the uint32 gimbal-lock flags).
void QuatToEulerRange(const ConvertSimdArgs& a, std::size_t begin, std::size_t end) {
  const DF d;
  if (a.flagsOnly) {
    const hn::RebindToUnsigned<DF> du;
    RunRange<4, 1>(d, a, begin, end, [&](const float* HWY_RESTRICT in, float* HWY_RESTRICT out) VKROT_LAMBDA_INLINE {
      VF e0 = hn::Zero(d), e1 = e0, e2 = e0;
      MF locked;
      EulerOfQuat<true>(d, a, LoadQuat(d, a.wxyzIn, in), e0, e1, e2, locked);
      hn::StoreU(hn::BitCast(d, hn::IfThenElseZero(hn::RebindMask(du, locked), hn::Set(du, 1u))), d, out);
    });
    return;
  }
  RunRange<4, 3>(d, a, begin, end, [&](const float* HWY_RESTRICT in, float* HWY_RESTRICT out) VKROT_LAMBDA_INLINE {
    VF e0, e1, e2;
    MF locked;
    EulerOfQuat<false>(d, a, LoadQuat(d, a.wxyzIn, in), e0, e1, e2, locked);
    StoreXyz(d, e0, e1, e2, out);
  });
}

// quatFromEuler's method (ref::fromEuler, normalised): the products by the axis rotations
// without their zero components, one normalisation by a Newton step (the product of three unit
// quaternions of float sines and cosines is unit to within a few ULP) where the reference
// normalises twice with square roots and divisions.
void EulerToQuatRange(const ConvertSimdArgs& a, std::size_t begin, std::size_t end) {
  const DF d;
  RunRange<3, 4>(d, a, begin, end, [&](const float* HWY_RESTRICT in, float* HWY_RESTRICT out) VKROT_LAMBDA_INLINE {
    VF e[3];
    LoadXyz(d, in, e[0], e[1], e[2]);
    VF s[3], c[3];
    VKROT_UNROLL
    for (int t = 0; t < 3; ++t) {
      conv::SinCosHalfTurn(d, hn::Set(d, 0.5f) * (e[t] * hn::Set(d, a.inScale)), s[t], c[t]);
    }
    // intrinsic: e0 e1 e2, extrinsic: e2 e1 e0 (the vectors picked by constant indices: an index
    // known only at run time would put s and c on the stack)
    const bool intr = a.intrinsic;
    const VF s0 = intr ? s[0] : s[2], c0 = intr ? c[0] : c[2], s2 = intr ? s[2] : s[0], c2 = intr ? c[2] : c[0];
    const int k0 = intr ? a.axes[0] : a.axes[2], k2 = intr ? a.axes[2] : a.axes[0];
    const VF zero = hn::Zero(d);
    Quat4 q{k0 == 0 ? s0 : zero, k0 == 1 ? s0 : zero, k0 == 2 ? s0 : zero, c0};
    q = conv::MultiplyAxis(q, a.axes[1], s[1], c[1]);
    q = conv::MultiplyAxis(q, k2, s2, c2);
    conv::NormalizeNearUnit(d, q.x, q.y, q.z, q.w);
    StoreQuat(d, a.wxyzOut, q, out);
  });
}

}  // namespace vkrot::cpufast::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace vkrot::cpufast {

HWY_EXPORT(QuatToMatrixRange);
HWY_EXPORT(MatrixToQuatRange);
HWY_EXPORT(QuatToEulerRange);
HWY_EXPORT(EulerToQuatRange);

namespace {
// Matrix outputs and matrix inputs' quaternions from this size on bypass the caches (they would
// only evict the input, and their read-for-ownership costs bandwidth). The Euler pair's loops
// are bound by their arithmetic, not by memory: for them the streaming path's copy through a
// buffer cost more CPU time than the read-for-ownership (Euler -> quat 25% more by perf).
constexpr std::size_t kStreamBytes = std::size_t(16) << 20;
}  // namespace

bool convertRotationsSimd(ThreadPool& pool, const iface::ConvertParams& p, const float* in, void* out,
                          std::size_t n) {
  using RangeFn = void (*)(const ConvertSimdArgs&, std::size_t, std::size_t);
  const bool quatIn = p.from == iface::kRotQuatXyzw || p.from == iface::kRotQuatWxyz;
  const bool quatOut = p.to == iface::kRotQuatXyzw || p.to == iface::kRotQuatWxyz;
  if (quatOut && (p.options & (iface::kConvConjugate | iface::kConvInverse)) != 0) return false;
  ConvertSimdArgs a{};
  a.in = in;
  a.out = static_cast<float*>(out);
  a.wxyzIn = p.from == iface::kRotQuatWxyz;
  a.wxyzOut = p.to == iface::kRotQuatWxyz;
  a.inScale = (p.options & iface::kConvDegreesIn) ? 0.017453292519943295f : 1.0f;
  a.outScale = (p.options & iface::kConvDegreesOut) ? 57.29577951308232f : 1.0f;
  a.axes[0] = int(p.axes & 15u), a.axes[1] = int((p.axes >> 4) & 15u), a.axes[2] = int((p.axes >> 8) & 15u);
  a.intrinsic = (p.axes & 4096u) != 0;
  // eulerFromQuat's indices
  a.proper = a.axes[0] == a.axes[2];
  a.i = a.intrinsic ? a.axes[2] : a.axes[0];
  a.j = a.axes[1];
  a.k = a.proper ? 3 - a.i - a.j : (a.intrinsic ? a.axes[0] : a.axes[2]);
  a.sign = float((a.i - a.j) * (a.j - a.k) * (a.k - a.i) / 2);
  for (int ax : a.axes)
    if (ax < 0 || ax > 2) return false;
  std::size_t outFloats = 0;
  RangeFn fn = nullptr;
  bool streamable = true;
  if (quatIn && p.to == iface::kRotMatrix) {
    fn = HWY_DYNAMIC_DISPATCH(QuatToMatrixRange), outFloats = 9;
  } else if (p.from == iface::kRotMatrix && quatOut) {
    fn = HWY_DYNAMIC_DISPATCH(MatrixToQuatRange), outFloats = 4;
  } else if (quatIn && (p.to == iface::kRotEuler || p.to == iface::kRotGimbalFlag)) {
    a.flagsOnly = p.to == iface::kRotGimbalFlag;
    fn = HWY_DYNAMIC_DISPATCH(QuatToEulerRange), outFloats = a.flagsOnly ? 1 : 3, streamable = false;
  } else if (p.from == iface::kRotEuler && quatOut) {
    fn = HWY_DYNAMIC_DISPATCH(EulerToQuatRange), outFloats = 4, streamable = false;
  } else {
    return false;
  }
  a.stream = streamable && n * outFloats * sizeof(float) >= kStreamBytes;
  forRange(pool, n, [&](std::size_t b, std::size_t e) { fn(a, b, e); });
  return true;
}

}  // namespace vkrot::cpufast
#endif  // HWY_ONCE
