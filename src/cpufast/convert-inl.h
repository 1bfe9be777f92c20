// Per-target vector building blocks of the CPU fast path's conversions (cpufast/convert_simd.cpp;
// Highway, included once per target, hence the toggling include guard). The *Ref functions
// repeat the float operations of the scalar reference (vkrot/reference_convert.hpp,
// src/cpu/reference.cpp) in the same order, so that with -ffp-contract=off every lane gets the
// reference's bits; the others are cheaper forms with their own error stated. All use only
// IEEE-rounded operations (no FMA, no approximate reciprocals), so every SIMD target gives the
// same bits.

#if defined(VKROT_CPUFAST_CONVERT_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef VKROT_CPUFAST_CONVERT_INL_H_
#undef VKROT_CPUFAST_CONVERT_INL_H_
#else
#define VKROT_CPUFAST_CONVERT_INL_H_
#endif

#include <cstddef>

#include "cpufast/math-inl.h"
#include "hwy/highway.h"

// Loops over the 3 or 9 vectors of a matrix unrolled completely: GCC keeps arrays of vectors
// indexed by a loop counter on the stack, a store and a load per entry and step.
#ifndef VKROT_UNROLL
#define VKROT_UNROLL _Pragma("GCC unroll 16")
#endif

HWY_BEFORE_NAMESPACE();
namespace vkrot::cpufast::HWY_NAMESPACE {
namespace conv {

// ---------------------------------------------------------------- 9 interleaved floats

// A row-major 3x3 matrix per element, m[k] holding entry k of every lane's element. Stored as
// a 3-way interleave of 3-way interleaves: B_c = interleave(m[c], m[c+3], m[c+6]) (3 vectors),
// then interleave(B_0[j], B_1[j], B_2[j]) is floats 3Nj .. 3N(j+1) of the output, which is
// element-major 9 floats each (lane l's m0 .. m8). Loading is the same backwards. On AVX-512
// both rounds stay in registers (math-inl.h's two-source permutes, 36 per 16 matrices each
// way); elsewhere the middle round goes through an aligned buffer on the stack.
#if HWY_TARGET == HWY_AVX3 || HWY_TARGET == HWY_AVX3_DL

// x, y, z of the 16 triples in a, b, c (48 consecutive floats), and back.
HWY_INLINE void Deinterleave3(VF a, VF b, VF c, VF& x, VF& y, VF& z) {
  using detail::Permute2;
  x = Permute2(Permute2(a, detail::kDe3X1, b), detail::kDe3X2, c);
  y = Permute2(Permute2(a, detail::kDe3Y1, b), detail::kDe3Y2, c);
  z = Permute2(Permute2(a, detail::kDe3Z1, b), detail::kDe3Z2, c);
}
HWY_INLINE void Interleave3(VF x, VF y, VF z, VF& a, VF& b, VF& c) {
  using detail::Permute2;
  a = Permute2(Permute2(x, detail::kIn3A1, y), detail::kIn3A2, z);
  b = Permute2(Permute2(x, detail::kIn3B1, y), detail::kIn3B2, z);
  c = Permute2(Permute2(x, detail::kIn3C1, y), detail::kIn3C2, z);
}

// The 9 vectors of output floats 16 v .. 16 v + 15 (v = 0 .. 8) of the matrices m.
HWY_INLINE void Interleave9(const VF (&m)[9], VF (&o)[9]) {
  VF b[3][3];
  VKROT_UNROLL
  for (int c = 0; c < 3; ++c) Interleave3(m[c], m[c + 3], m[c + 6], b[c][0], b[c][1], b[c][2]);
  VKROT_UNROLL
  for (int j = 0; j < 3; ++j) {
    Interleave3(b[0][j], b[1][j], b[2][j], o[3 * j], o[3 * j + 1], o[3 * j + 2]);
  }
}

HWY_INLINE void Store9(DF d, const VF (&m)[9], float* HWY_RESTRICT p) {
  VF o[9];
  Interleave9(m, o);
  VKROT_UNROLL
  for (int v = 0; v < 9; ++v) hn::StoreU(o[v], d, p + 16 * v);
}

HWY_INLINE void Load9(DF d, const float* HWY_RESTRICT p, VF (&m)[9]) {
  VF b[3][3];
  VKROT_UNROLL
  for (int j = 0; j < 3; ++j) {
    const float* HWY_RESTRICT q = p + 48 * j;
    Deinterleave3(hn::LoadU(d, q), hn::LoadU(d, q + 16), hn::LoadU(d, q + 32), b[0][j], b[1][j],
                  b[2][j]);
  }
  VKROT_UNROLL
  for (int c = 0; c < 3; ++c) Deinterleave3(b[c][0], b[c][1], b[c][2], m[c], m[c + 3], m[c + 6]);
}

#else

HWY_INLINE void Store9(DF d, const VF (&m)[9], float* HWY_RESTRICT p) {
  const std::size_t n = hn::Lanes(d);
  alignas(64) float b[3][3 * kMaxLanes];
  VKROT_UNROLL
  for (int c = 0; c < 3; ++c) StoreXyz(d, m[c], m[c + 3], m[c + 6], b[c]);
  VKROT_UNROLL
  for (std::size_t j = 0; j < 3; ++j) {
    StoreXyz(d, hn::Load(d, b[0] + n * j), hn::Load(d, b[1] + n * j), hn::Load(d, b[2] + n * j),
             p + 3 * n * j);
  }
}

HWY_INLINE void Load9(DF d, const float* HWY_RESTRICT p, VF (&m)[9]) {
  const std::size_t n = hn::Lanes(d);
  alignas(64) float b[3][3 * kMaxLanes];
  VKROT_UNROLL
  for (std::size_t j = 0; j < 3; ++j) {
    VF x, y, z;
    LoadXyz(d, p + 3 * n * j, x, y, z);
    hn::Store(x, d, b[0] + n * j);
    hn::Store(y, d, b[1] + n * j);
    hn::Store(z, d, b[2] + n * j);
  }
  VKROT_UNROLL
  for (int c = 0; c < 3; ++c) LoadXyz(d, b[c], m[c], m[c + 3], m[c + 6]);
}

#endif

// ---------------------------------------------------------------- scalar formulas on vectors

// atanCore (src/cpu/reference.cpp): z + z z^2 p(z^2), Cephes' atanf polynomial.
HWY_INLINE VF AtanCoreRef(DF d, VF z) {
  const VF z2 = z * z;
  const VF p = ((hn::Set(d, 8.05374449538e-2f) * z2 - hn::Set(d, 1.38776856032e-1f)) * z2 +
                hn::Set(d, 1.99777106478e-1f)) * z2 -
               hn::Set(d, 3.33329491539e-1f);
  return z + (z * z2) * p;
}

// atan2(y, x) for y, x >= 0 with one division: the reference's reduction (atan01 above
// tan(pi/8) takes pi/4 + atan((z - 1)/(z + 1))) done on the pair, (lo - hi)/(lo + hi) instead
// of (lo/hi - 1)/(lo/hi + 1) (three roundings instead of four), then the same polynomial, so no
// less accurate than the reference's (the Euler bounds hold: convert_fast_test, convert_ops_test).
// atan2(0, 0) = 0; NaN in -> NaN out.
HWY_INLINE VF Atan2NonNegativeFast(DF d, VF y, VF x) {
  const MF below = y <= x;
  const VF lo = hn::IfThenElse(below, y, x), hi = hn::IfThenElse(below, x, y);
  const MF mid = lo > hn::Set(d, 0.41421356237f) * hi;
  const VF num = hn::IfThenElse(mid, lo - hi, lo), den = hn::IfThenElse(mid, lo + hi, hi);
  VF r = AtanCoreRef(d, num / den);
  r = hn::IfThenElse(mid, hn::Set(d, 0.785398163397448309616f) + r, r);
  const VF lowHalf = hn::IfThenElse(x == hn::Zero(d), hn::Zero(d), r);
  return hn::IfThenElse(below, lowHalf, hn::Set(d, 1.57079632679489661923f) - r);
}

// atan2Full's quadrants on Atan2NonNegativeFast.
HWY_INLINE VF Atan2FullFast(DF d, VF y, VF x) {
  VF r = Atan2NonNegativeFast(d, hn::Abs(y), hn::Abs(x));
  r = hn::IfThenElse(x < hn::Zero(d), hn::Set(d, 3.14159265358979323846f) - r, r);
  return hn::IfThenElse(y < hn::Zero(d), hn::Neg(r), r);
}

// q / |q| with one square root and one division (1/|q|, then four products): within 2 ULP per
// component (the reference divides each: 1 ULP).
HWY_INLINE void NormalizeReciprocal(DF d, VF& x, VF& y, VF& z, VF& w) {
  const VF r = hn::Set(d, 1.0f) / hn::Sqrt(((x * x + y * y) + z * z) + w * w);
  x = x * r;
  y = y * r;
  z = z * r;
  w = w * r;
}

// q / |q| for q already unit to within a few ULP (|q|^2 = 1 + e): one Newton step for 1/sqrt
// from 1, q (1.5 - 0.5 |q|^2), relative error 3/8 e^2 (4e-13 for |e| <= 1e-6, which products of
// float sines and cosines stay within) plus the roundings. No square root, no division.
HWY_INLINE void NormalizeNearUnit(DF d, VF& x, VF& y, VF& z, VF& w) {
  const VF n2 = ((x * x + y * y) + z * z) + w * w;
  const VF r = hn::Set(d, 1.5f) - hn::Set(d, 0.5f) * n2;
  x = x * r;
  y = y * r;
  z = z * r;
  w = w * r;
}

// eulerFromQuat's wrap of (-3 pi, 3 pi) into (-pi, pi].
HWY_INLINE VF WrapRef(DF d, VF x) {
  const VF pi = hn::Set(d, 3.14159265358979323846f);
  const VF twoPi = hn::Set(d, 2.0f * 3.14159265358979323846f);
  return hn::IfThenElse(x > pi, x - twoPi, hn::IfThenElse(x <= hn::Neg(pi), x + twoPi, x));
}

struct Quat4 {
  VF x, y, z, w;
};

// p (c + s e_k): the Hamilton product by a rotation about axis k (0, 1, 2 = x, y, z) written
// without its zero components (8 products and 4 sums instead of ref::multiply's 16 and 12).
HWY_INLINE Quat4 MultiplyAxis(const Quat4& p, int k, VF s, VF c) {
  if (k == 0) return {c * p.x + s * p.w, c * p.y + s * p.z, c * p.z - s * p.y, c * p.w - s * p.x};
  if (k == 1) return {c * p.x - s * p.z, c * p.y + s * p.w, c * p.z + s * p.x, c * p.w - s * p.y};
  return {c * p.x + s * p.y, c * p.y - s * p.x, c * p.z + s * p.w, c * p.w - s * p.z};
}

// sin x and cos x of float lanes for the half angles of Euler -> quaternion: lanes with
// |x| <= float(pi/2) (every half angle of angles in [-pi, pi]) take Cephes' sinf/cosf polynomials
// on [-pi/4, pi/4] in float, the upper quarter reflected through pi/2 - |x| (pi/2 in two parts;
// the subtraction is exact there), within about 1 ULP of the true values (absolute 6e-8 near
// cos = 0); the other lanes take math-inl.h's SinCosOmc (0.51 ULP, any x). Each lane's path
// depends on its own x only.
HWY_INLINE void SinCosHalfTurn(DF d, VF x, VF& s, VF& c) {
  const VF ax = hn::Abs(x);
  const VF pio2Hi = hn::Set(d, 1.57079637050628662109375f);
  const MF upper = ax > hn::Set(d, 0.785398185253143310546875f);  // float(pi/2) / 2
  const VF r = hn::IfThenElse(upper, (pio2Hi - ax) + hn::Set(d, -4.37113900018624283e-8f), ax);
  const VF z = r * r;
  const VF sr = r + (r * z) * ((hn::Set(d, -1.9515295891e-4f) * z + hn::Set(d, 8.3321608736e-3f)) * z -
                               hn::Set(d, 1.6666654611e-1f));
  const VF cr = ((z * z) * ((hn::Set(d, 2.443315711809948e-5f) * z - hn::Set(d, 1.388731625493765e-3f)) * z +
                            hn::Set(d, 4.166664568298827e-2f)) -
                 hn::Set(d, 0.5f) * z) +
                hn::Set(d, 1.0f);
  s = hn::CopySign(hn::IfThenElse(upper, cr, sr), x);
  c = hn::IfThenElse(upper, sr, cr);
  const MF inRange = ax <= pio2Hi;
  if (HWY_UNLIKELY(!hn::AllTrue(d, inRange))) {
    VF sl, cl, omc;
    SinCosOmc(d, x, sl, cl, omc);
    s = hn::IfThenElse(inRange, s, sl);
    c = hn::IfThenElse(inRange, c, cl);
  }
}

}  // namespace conv
}  // namespace vkrot::cpufast::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#endif  // VKROT_CPUFAST_CONVERT_INL_H_
