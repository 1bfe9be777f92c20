// The rotation spline of the CPU fast path (cpufast/spline.hpp) as a SIMD kernel, compiled once
// per target by Highway's foreach_target and dispatched at run time. Per vector of queries: the
// clamp, the segment search (splineSegment's binary search, all lanes at once with gathers from
// the table), the fraction u and the cubic as the reference computes them (the same bits), then
// only the output asked for: q_s exp(v) normalised, or J(v) v', or J(v) v'' + the non-linear
// term, with vkrot's own sin/cos (math-inl.h) in place of the C library's. The spline de-skew
// runs the same rotation code on the pose table, then rotateUnit's formula and the translation.
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "cpufast/cpufast.hpp"
#include "cpufast/kernel_args.hpp"
#include "cpufast/spline.hpp"
#include "vkrot/reference_trajectory.hpp"

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "cpufast/spline_simd.cpp"
#include "hwy/foreach_target.h"  // IWYU pragma: keep
// (Order matters: foreach_target re-includes this file once per target, then highway.h and the
// per-target headers.)
#include "hwy/highway.h"

#include "cpufast/math-inl.h"

HWY_BEFORE_NAMESPACE();
namespace vkrot::cpufast::HWY_NAMESPACE {
namespace {

using DI = hn::RebindToSigned<DF>;
using VI = hn::Vec<DI>;

constexpr double factorial(int n) { return n <= 1 ? 1.0 : n * factorial(n - 1); }

// The reference's series of k2, k1n, k2n in x = theta^2 (src/cpu/spline.cpp: 9 terms, each
// constant computed in double and rounded to float), highest power first for Horner: the
// reference's loop starts from r = 0, and 0 * x + c rounds to c, so the bits are the same.
struct Series {
  float k2[9], k1n[9], k2n[9];
};
constexpr Series makeSeries() {
  Series s{};
  for (int m = 8; m >= 0; --m) {
    s.k2[8 - m] = float((m % 2 ? -1.0 : 1.0) / factorial(2 * m + 3));
    s.k1n[8 - m] = float((m % 2 ? -1.0 : 1.0) * (2 * m + 2) / factorial(2 * m + 4));
    s.k2n[8 - m] = float((m % 2 ? 1.0 : -1.0) * (2 * m + 2) / factorial(2 * m + 5));
  }
  return s;
}
inline constexpr Series kSeries = makeSeries();

struct V3 {
  VF x, y, z;
};

HWY_INLINE V3 CrossV(const V3& a, const V3& b) {
  V3 c;
  Cross(a.x, a.y, a.z, b.x, b.y, b.z, c.x, c.y, c.z);
  return c;
}

// rate(v, vd): vd - k1 (v x vd) + k2 (v x (v x vd)), as the reference groups it.
HWY_INLINE V3 Rate(const V3& v, const V3& vd, VF k1, VF k2) {
  const V3 cp = CrossV(v, vd);
  const V3 ccp = CrossV(v, cp);
  return {(vd.x - k1 * cp.x) + k2 * ccp.x, (vd.y - k1 * cp.y) + k2 * ccp.y, (vd.z - k1 * cp.z) + k2 * ccp.z};
}

// The reference's non-linear term: dot(v, vd) (k1n cp + k2n ccp) + k2 (vd x cp).
HWY_INLINE V3 Nonlinear(const V3& v, const V3& vd, VF k2, VF k1n, VF k2n) {
  const V3 cp = CrossV(v, vd);
  const V3 ccp = CrossV(v, cp);
  const V3 dccp = CrossV(vd, cp);
  const VF dp = Dot3(v.x, v.y, v.z, vd.x, vd.y, vd.z);
  return {dp * (k1n * cp.x + k2n * ccp.x) + k2 * dccp.x, dp * (k1n * cp.y + k2n * ccp.y) + k2 * dccp.y,
          dp * (k1n * cp.z + k2n * ccp.z) + k2 * dccp.z};
}

// sinc(x) of the float reference for x >= 0 given s = sin x: its series below 0.25, s / x above.
HWY_INLINE VF SincFrom(DF d, VF x, VF s) {
  const VF one = hn::Set(d, 1.0f);
  const VF x2 = x * x;
  const VF series = one - x2 * hn::Set(d, 1.0f / 6.0f) *
                              (one - x2 * hn::Set(d, 1.0f / 20.0f) * (one - x2 * hn::Set(d, 1.0f / 42.0f)));
  return hn::IfThenElse(x < hn::Set(d, 0.25f), series, s / x);
}

// The clamped time and the index of its segment's first float (segment stride 16 for
// makeSplineTable, 24 for makeSplinePoseTable).
template <int kSegmentFloats>
HWY_INLINE VI SegmentBase(DF d, const float* HWY_RESTRICT times, std::uint32_t k, const float* HWY_RESTRICT tp,
                          VF& t) {
  const DI di;
  // The clamp (the range is +-inf without OutOfRange::Clamp), then splineSegment: the largest i
  // in [0, K - 2] with times[i] < t, or == t with a non-positive low part. Lanes whose interval
  // is down to one segment keep it while the others go on.
  t = hn::Min(hn::Max(hn::LoadU(d, tp), hn::Set(d, times[2 * k])), hn::Set(d, times[2 * k + 1]));
  VI lo = hn::Zero(di), hi = hn::Set(di, static_cast<std::int32_t>(k - 1));
  const VI one = hn::Set(di, 1);
  for (;;) {
    const auto active = (hi - lo) > one;
    if (hn::AllFalse(di, active)) break;
    const VI mid = hn::ShiftRight<1>(lo + hi);
    const VF h = hn::GatherIndex(d, times, mid);
    const VF hLo = hn::GatherIndex(d, times + k, mid);
    const auto left = hn::RebindMask(di, hn::Or(h < t, hn::And(h == t, hLo <= hn::Zero(d))));
    lo = hn::IfThenElse(hn::And(active, left), mid, lo);
    hi = hn::IfThenElse(hn::AndNot(left, active), mid, hi);
  }
  // K <= 2^24: no overflow.
  static_assert(kSegmentFloats == 16 || kSegmentFloats == 24);
  if constexpr (kSegmentFloats == 16) return hn::ShiftLeft<4>(lo);
  return hn::Add(hn::ShiftLeft<4>(lo), hn::ShiftLeft<3>(lo));
}

// normalize(q_s exp(v)), exp(v) = ((1/2) sinc(theta/2) v, cos(theta/2)), theta = |v|; multiply(a,
// b) as the reference: (a.w b.xyz + b.w a.xyz + a.xyz x b.xyz, a.w b.w - a.xyz . b.xyz).
HWY_INLINE void RotationOf(DF d, VF qx, VF qy, VF qz, VF qw, const V3& v, VF sincHalf, VF cosHalf, VF& rx, VF& ry,
                           VF& rz, VF& rw) {
  const VF hs = hn::Set(d, 0.5f) * sincHalf;
  const VF ex = hs * v.x, ey = hs * v.y, ez = hs * v.z, ew = cosHalf;
  VF cx, cy, cz;
  Cross(qx, qy, qz, ex, ey, ez, cx, cy, cz);
  rx = (qw * ex + ew * qx) + cx;
  ry = (qw * ey + ew * qy) + cy;
  rz = (qw * ez + ew * qz) + cz;
  rw = qw * ew - Dot3(qx, qy, qz, ex, ey, ez);
  Normalize4(d, rx, ry, rz, rw);
}

// One vector of queries (`kWhat`: the SplineOutput) from tp into out (4 or 3 floats a query).
template <SplineOutput kWhat>
HWY_INLINE void SplineVector(DF d, const SplineArgs& a, const float* HWY_RESTRICT tp, float* HWY_RESTRICT out) {
  VF t;
  const VI base = SegmentBase<16>(d, a.times, a.keyCount, tp, t);
  const auto at = [&](int j) VKROT_LAMBDA_INLINE { return hn::GatherIndex(d, a.segments + j, base); };
  const VF invDt = at(11);
  const VF u = (t - at(7)) * invDt + at(15);
  const V3 ca{at(4), at(5), at(6)}, cb{at(8), at(9), at(10)}, cc{at(12), at(13), at(14)};
  // v = ((C u + B) u + A) u, as the reference.
  const V3 v{((cc.x * u + cb.x) * u + ca.x) * u, ((cc.y * u + cb.y) * u + ca.y) * u,
             ((cc.z * u + cb.z) * u + ca.z) * u};
  const VF theta = hn::Sqrt(Dot3(v.x, v.y, v.z, v.x, v.y, v.z));
  const VF half = hn::Set(d, 0.5f) * theta;
  VF sh, ch, omch;
  SinCosOmc(d, half, sh, ch, omch);
  const VF sincHalf = SincFrom(d, half, sh);
  if constexpr (kWhat == SplineOutput::Rotation) {
    VF rx, ry, rz, rw;
    RotationOf(d, at(0), at(1), at(2), at(3), v, sincHalf, ch, rx, ry, rz, rw);
    StoreXyzw(d, rx, ry, rz, rw, out);
  } else {
    // The coefficients: k1 = sinc(theta/2)^2 / 2; below theta = 2 the series, above the closed
    // forms (with sin and cos of theta itself, only when some lane needs them).
    const VF k1 = hn::Set(d, 0.5f) * sincHalf * sincHalf;
    const VF x = theta * theta;
    const MF closed = theta >= hn::Set(d, 2.0f);
    const bool anyClosed = !hn::AllFalse(d, closed);
    VF sn = hn::Zero(d), cs = hn::Zero(d), omc;
    if (anyClosed) SinCosOmc(d, theta, sn, cs, omc);
    VF k2 = Horner(d, x, kSeries.k2);
    if (anyClosed) k2 = hn::IfThenElse(closed, (theta - sn) / (x * theta), k2);
    if constexpr (kWhat == SplineOutput::Velocity) {
      // v' = ((3 C u + 2 B) u + A) inv_dt.
      const VF three = hn::Set(d, 3.0f), two = hn::Set(d, 2.0f);
      const V3 vd{((three * cc.x * u + two * cb.x) * u + ca.x) * invDt,
                  ((three * cc.y * u + two * cb.y) * u + ca.y) * invDt,
                  ((three * cc.z * u + two * cb.z) * u + ca.z) * invDt};
      const V3 w = Rate(v, vd, k1, k2);
      StoreXyz(d, w.x, w.y, w.z, out);
    } else {
      const VF three = hn::Set(d, 3.0f), two = hn::Set(d, 2.0f), six = hn::Set(d, 6.0f);
      const V3 vd{((three * cc.x * u + two * cb.x) * u + ca.x) * invDt,
                  ((three * cc.y * u + two * cb.y) * u + ca.y) * invDt,
                  ((three * cc.z * u + two * cb.z) * u + ca.z) * invDt};
      // v'' = (6 C u + 2 B) inv_dt^2.
      const VF invDt2 = invDt * invDt;
      const V3 vdd{(six * cc.x * u + two * cb.x) * invDt2, (six * cc.y * u + two * cb.y) * invDt2,
                   (six * cc.z * u + two * cb.z) * invDt2};
      VF k1n = Horner(d, x, kSeries.k1n), k2n = Horner(d, x, kSeries.k2n);
      if (anyClosed) {
        const VF x2 = x * x;
        k1n = hn::IfThenElse(closed, (two * k1 * x - theta * sn) / x2, k1n);
        k2n = hn::IfThenElse(closed, (hn::Set(d, -2.0f) * theta + three * sn - theta * cs) / (x2 * theta), k2n);
      }
      const V3 r = Rate(v, vdd, k1, k2);
      const V3 nl = Nonlinear(v, vd, k2, k1n, k2n);
      StoreXyz(d, r.x + nl.x, r.y + nl.y, r.z + nl.z, out);
    }
  }
}

template <SplineOutput kWhat>
HWY_INLINE void SplineRangeOf(const SplineArgs& a, std::size_t begin, std::size_t end) {
  const DF d;
  constexpr std::size_t kOut = kWhat == SplineOutput::Rotation ? 4 : 3;
  ForEachVector(
      d, begin, end,
      [&](std::size_t i) VKROT_LAMBDA_INLINE { SplineVector<kWhat>(d, a, a.t + i, a.out + kOut * i); },
      [&](std::size_t i, std::size_t count) VKROT_LAMBDA_INLINE {
        // The tail padded with its first query, so that the padding takes no slow path.
        alignas(64) float t[kMaxLanes], out[4 * kMaxLanes];
        for (std::size_t j = 0; j < kMaxLanes; ++j) t[j] = a.t[i];
        std::memcpy(t, a.t + i, count * sizeof(float));
        SplineVector<kWhat>(d, a, t, out);
        std::memcpy(a.out + kOut * i, out, kOut * count * sizeof(float));
      });
}

// De-skew with the spline, one vector of points (ref::deskewSpline): the rotation as above on
// the pose table (24 floats a segment), applied by rotateUnit's formula p + w t + v x t with
// t = 2 (v x p), then T_s + u dT_s unless rotateOnly. xyzw points keep their w.
template <std::size_t kStride>
HWY_INLINE void DeskewSplineVector(DF d, const DeskewSplineArgs& a, const float* HWY_RESTRICT tp,
                                   const float* HWY_RESTRICT in, float* HWY_RESTRICT out) {
  VF t;
  const VI base = SegmentBase<24>(d, a.times, a.keyCount, tp, t);
  const auto at = [&](int j) VKROT_LAMBDA_INLINE { return hn::GatherIndex(d, a.segments + j, base); };
  const VF u = (t - at(7)) * at(11) + at(15);
  const V3 ca{at(4), at(5), at(6)}, cb{at(8), at(9), at(10)}, cc{at(12), at(13), at(14)};
  const V3 v{((cc.x * u + cb.x) * u + ca.x) * u, ((cc.y * u + cb.y) * u + ca.y) * u,
             ((cc.z * u + cb.z) * u + ca.z) * u};
  const VF half = hn::Set(d, 0.5f) * hn::Sqrt(Dot3(v.x, v.y, v.z, v.x, v.y, v.z));
  VF sh, ch, omch;
  SinCosOmc(d, half, sh, ch, omch);
  VF qx, qy, qz, qw;
  RotationOf(d, at(0), at(1), at(2), at(3), v, SincFrom(d, half, sh), ch, qx, qy, qz, qw);
  VF px, py, pz, pw;
  if constexpr (kStride == 4) {
    LoadXyzw(d, in, px, py, pz, pw);
  } else {
    LoadXyz(d, in, px, py, pz);
  }
  VF cx, cy, cz;
  Cross(qx, qy, qz, px, py, pz, cx, cy, cz);
  const VF two = hn::Set(d, 2.0f);
  const VF tx = cx * two, ty = cy * two, tz = cz * two;
  VF ux, uy, uz;
  Cross(qx, qy, qz, tx, ty, tz, ux, uy, uz);
  VF rx = (px + tx * qw) + ux, ry = (py + ty * qw) + uy, rz = (pz + tz * qw) + uz;
  if (!a.rotateOnly) {
    rx = rx + (at(16) + u * at(20));
    ry = ry + (at(17) + u * at(21));
    rz = rz + (at(18) + u * at(22));
  }
  if constexpr (kStride == 4) {
    StoreXyzw(d, rx, ry, rz, pw, out);
  } else {
    StoreXyz(d, rx, ry, rz, out);
  }
}

template <std::size_t kStride>
HWY_INLINE void DeskewSplineOf(const DeskewSplineArgs& a, std::size_t begin, std::size_t end) {
  const DF d;
  ForEachVector(
      d, begin, end,
      [&](std::size_t i) VKROT_LAMBDA_INLINE {
        DeskewSplineVector<kStride>(d, a, a.t + i, a.in + kStride * i, a.out + kStride * i);
      },
      [&](std::size_t i, std::size_t count) VKROT_LAMBDA_INLINE {
        alignas(64) float t[kMaxLanes], in[4 * kMaxLanes] = {}, out[4 * kMaxLanes];
        for (std::size_t j = 0; j < kMaxLanes; ++j) t[j] = a.t[i];
        std::memcpy(t, a.t + i, count * sizeof(float));
        std::memcpy(in, a.in + kStride * i, kStride * count * sizeof(float));
        DeskewSplineVector<kStride>(d, a, t, in, out);
        std::memcpy(a.out + kStride * i, out, kStride * count * sizeof(float));
      });
}

}  // namespace

void DeskewSplineRange(const DeskewSplineArgs& a, std::size_t begin, std::size_t end) {
  a.stride == 4 ? DeskewSplineOf<4>(a, begin, end) : DeskewSplineOf<3>(a, begin, end);
}

void RotationSplineRange(const SplineArgs& a, std::size_t begin, std::size_t end) {
  switch (a.what) {
    case SplineOutput::Rotation: SplineRangeOf<SplineOutput::Rotation>(a, begin, end); break;
    case SplineOutput::Velocity: SplineRangeOf<SplineOutput::Velocity>(a, begin, end); break;
    case SplineOutput::Acceleration: SplineRangeOf<SplineOutput::Acceleration>(a, begin, end); break;
  }
}

std::int64_t SplineDispatchedTarget() { return HWY_TARGET; }

}  // namespace vkrot::cpufast::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace vkrot::cpufast {

HWY_EXPORT(RotationSplineRange);
HWY_EXPORT(DeskewSplineRange);
HWY_EXPORT(SplineDispatchedTarget);

std::int64_t detail::splineKernelsTarget() { return HWY_DYNAMIC_DISPATCH(SplineDispatchedTarget)(); }

void rotationSpline(ThreadPool& pool, const float* table, std::uint32_t keyCount, const float* t, void* out,
                    SplineOutput what, std::size_t n) {
  const SplineArgs a{table, table + ref::KeyframeTable::timesFloats(keyCount), keyCount, t,
                     static_cast<float*>(out), what};
  forRange(pool, n, [&](std::size_t b, std::size_t e) { HWY_DYNAMIC_DISPATCH(RotationSplineRange)(a, b, e); });
}

void deskewSpline(ThreadPool& pool, const float* table, std::uint32_t keyCount, const float* t, const float* in,
                  float* out, std::size_t n, std::uint32_t stride, bool rotateOnly) {
  const DeskewSplineArgs a{table, table + ref::KeyframeTable::timesFloats(keyCount), keyCount, t, in, out, stride,
                           rotateOnly};
  forRange(pool, n, [&](std::size_t b, std::size_t e) { HWY_DYNAMIC_DISPATCH(DeskewSplineRange)(a, b, e); });
}

}  // namespace vkrot::cpufast
#endif  // HWY_ONCE
