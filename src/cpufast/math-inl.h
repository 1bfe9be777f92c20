// Per-target vector building blocks of the CPU fast path (Highway; included once per target by
// foreach_target, hence the toggling include guard). Each function mirrors the scalar reference
// (src/cpu/reference.cpp) operation for operation where the comment says so, so that with
// -ffp-contract=off the lanes get the reference's bits; the trigonometry is vkrot's own.

#if defined(VKROT_CPUFAST_MATH_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef VKROT_CPUFAST_MATH_INL_H_
#undef VKROT_CPUFAST_MATH_INL_H_
#else
#define VKROT_CPUFAST_MATH_INL_H_
#endif

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>

#include "hwy/highway.h"

HWY_BEFORE_NAMESPACE();
namespace vkrot::cpufast::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

using DF = hn::ScalableTag<float>;
using VF = hn::Vec<DF>;
using MF = hn::Mask<DF>;

// For the lambdas that kernels hand to the loops below: GCC does not always inline a lambda
// that is called from two places (the main loop and the tail), and an out-of-line call per
// vector spills every captured constant.
#define VKROT_LAMBDA_INLINE __attribute__((always_inline))

// Floats in the widest vector of any target (buffers for partial vectors at the end of a range).
inline constexpr std::size_t kMaxLanes = HWY_MAX_BYTES / sizeof(float);

// ---------------------------------------------------------------- interleaved loads and stores

// Points and quaternions are arrays of 3 or 4 floats; the kernels work on one vector per
// component. Highway's LoadInterleaved3/4 and StoreInterleaved3/4 do that on every target; on
// AVX-512 they take 29 (3) and 60 (4) shuffles per 16 elements, two-source permutes
// (vpermt2ps) take 12 and 16, which is what keeps rotate at memory speed.
#if HWY_TARGET == HWY_AVX3 || HWY_TARGET == HWY_AVX3_DL

namespace detail {
// permutex2var(a, idx, b): lane k = idx[k] < 16 ? a[idx[k]] : b[idx[k] - 16].
HWY_INLINE VF Permute2(VF a, const std::int32_t* idx, VF b) {
  return VF{_mm512_permutex2var_ps(a.raw, _mm512_load_si512(idx), b.raw)};
}
// Three vectors of packed xyz (48 floats) <-> x, y, z. First from A and B, then with C.
alignas(64) inline constexpr std::int32_t kDe3X1[16] = {0,  3,  6,  9, 12, 15, 18, 21,
                                                        24, 27, 30, 0, 0,  0,  0,  0};
alignas(64) inline constexpr std::int32_t kDe3X2[16] = {0, 1, 2,  3,  4,  5,  6,  7,
                                                        8, 9, 10, 17, 20, 23, 26, 29};
alignas(64) inline constexpr std::int32_t kDe3Y1[16] = {1,  4,  7,  10, 13, 16, 19, 22,
                                                        25, 28, 31, 0,  0,  0,  0,  0};
alignas(64) inline constexpr std::int32_t kDe3Y2[16] = {0, 1, 2,  3,  4,  5,  6,  7,
                                                        8, 9, 10, 18, 21, 24, 27, 30};
alignas(64) inline constexpr std::int32_t kDe3Z1[16] = {2,  5,  8, 11, 14, 17, 20, 23,
                                                        26, 29, 0, 0,  0,  0,  0,  0};
alignas(64) inline constexpr std::int32_t kDe3Z2[16] = {0, 1, 2,  3,  4,  5,  6,  7,
                                                        8, 9, 16, 19, 22, 25, 28, 31};
// Output vector v, lane m holds component (16v + m) % 3 of point (16v + m) / 3: x or y from
// (x, y) first, then z.
alignas(64) inline constexpr std::int32_t kIn3A1[16] = {0, 16, 0,  1, 17, 0,  2, 18,
                                                        0, 3,  19, 0, 4,  20, 0, 5};
alignas(64) inline constexpr std::int32_t kIn3A2[16] = {0,  1, 16, 3,  4,  17, 6,  7,
                                                        18, 9, 10, 19, 12, 13, 20, 15};
alignas(64) inline constexpr std::int32_t kIn3B1[16] = {21, 0,  6, 22, 0,  7, 23, 0,
                                                        8,  24, 0, 9,  25, 0, 10, 26};
alignas(64) inline constexpr std::int32_t kIn3B2[16] = {0, 21, 2,  3,  22, 5,  6,  23,
                                                        8, 9,  24, 11, 12, 25, 14, 15};
alignas(64) inline constexpr std::int32_t kIn3C1[16] = {0,  11, 27, 0,  12, 28, 0,  13,
                                                        29, 0,  14, 30, 0,  15, 31, 0};
alignas(64) inline constexpr std::int32_t kIn3C2[16] = {26, 1,  2,  27, 4,  5,  28, 7,
                                                        8,  29, 10, 11, 30, 13, 14, 31};
// Four vectors of xyzw (64 floats) <-> x, y, z, w: pairs of vectors to (x|y) and (z|w) halves,
// then halves of two pairs to whole components; the store goes back the same way.
alignas(64) inline constexpr std::int32_t kDe4XY[16] = {0, 4, 8, 12, 16, 20, 24, 28,
                                                        1, 5, 9, 13, 17, 21, 25, 29};
alignas(64) inline constexpr std::int32_t kDe4ZW[16] = {2, 6, 10, 14, 18, 22, 26, 30,
                                                        3, 7, 11, 15, 19, 23, 27, 31};
alignas(64) inline constexpr std::int32_t kLo8[16] = {0,  1,  2,  3,  4,  5,  6,  7,
                                                      16, 17, 18, 19, 20, 21, 22, 23};
alignas(64) inline constexpr std::int32_t kHi8[16] = {8,  9,  10, 11, 12, 13, 14, 15,
                                                      24, 25, 26, 27, 28, 29, 30, 31};
alignas(64) inline constexpr std::int32_t kIn4Lo[16] = {0, 8,  16, 24, 1, 9,  17, 25,
                                                        2, 10, 18, 26, 3, 11, 19, 27};
alignas(64) inline constexpr std::int32_t kIn4Hi[16] = {4, 12, 20, 28, 5, 13, 21, 29,
                                                        6, 14, 22, 30, 7, 15, 23, 31};
}  // namespace detail

HWY_INLINE void LoadXyz(DF d, const float* HWY_RESTRICT p, VF& x, VF& y, VF& z) {
  using detail::Permute2;
  const VF a = hn::LoadU(d, p), b = hn::LoadU(d, p + 16), c = hn::LoadU(d, p + 32);
  x = Permute2(Permute2(a, detail::kDe3X1, b), detail::kDe3X2, c);
  y = Permute2(Permute2(a, detail::kDe3Y1, b), detail::kDe3Y2, c);
  z = Permute2(Permute2(a, detail::kDe3Z1, b), detail::kDe3Z2, c);
}

HWY_INLINE void StoreXyz(DF d, VF x, VF y, VF z, float* HWY_RESTRICT p) {
  using detail::Permute2;
  hn::StoreU(Permute2(Permute2(x, detail::kIn3A1, y), detail::kIn3A2, z), d, p);
  hn::StoreU(Permute2(Permute2(x, detail::kIn3B1, y), detail::kIn3B2, z), d, p + 16);
  hn::StoreU(Permute2(Permute2(x, detail::kIn3C1, y), detail::kIn3C2, z), d, p + 32);
}

HWY_INLINE void LoadXyzw(DF d, const float* HWY_RESTRICT p, VF& x, VF& y, VF& z, VF& w) {
  using detail::Permute2;
  const VF a = hn::LoadU(d, p), b = hn::LoadU(d, p + 16), c = hn::LoadU(d, p + 32),
           e = hn::LoadU(d, p + 48);
  const VF xy0 = Permute2(a, detail::kDe4XY, b), zw0 = Permute2(a, detail::kDe4ZW, b);
  const VF xy1 = Permute2(c, detail::kDe4XY, e), zw1 = Permute2(c, detail::kDe4ZW, e);
  x = Permute2(xy0, detail::kLo8, xy1);
  y = Permute2(xy0, detail::kHi8, xy1);
  z = Permute2(zw0, detail::kLo8, zw1);
  w = Permute2(zw0, detail::kHi8, zw1);
}

HWY_INLINE void StoreXyzw(DF d, VF x, VF y, VF z, VF w, float* HWY_RESTRICT p) {
  using detail::Permute2;
  const VF xy0 = Permute2(x, detail::kLo8, y), xy1 = Permute2(x, detail::kHi8, y);
  const VF zw0 = Permute2(z, detail::kLo8, w), zw1 = Permute2(z, detail::kHi8, w);
  hn::StoreU(Permute2(xy0, detail::kIn4Lo, zw0), d, p);
  hn::StoreU(Permute2(xy0, detail::kIn4Hi, zw0), d, p + 16);
  hn::StoreU(Permute2(xy1, detail::kIn4Lo, zw1), d, p + 32);
  hn::StoreU(Permute2(xy1, detail::kIn4Hi, zw1), d, p + 48);
}

#elif HWY_TARGET == HWY_AVX2

// AVX2 has no two-source permute across 128-bit halves; Highway's LoadInterleaved3/4 and
// StoreInterleaved3/4 move whole halves with vperm2f128 first. Here the halves come from
// memory instead: 128-bit loads into the low half, vinsertf128 from memory into the high half
// (a load and a blend, no lane-crossing shuffle), and 128-bit stores of each half on the way
// out; in between, in-lane shuffles only: 5 (xyz) and 8 (xyzw) each way per 8 points.
// (Intel's "3D Vector Normalization Using 256-Bit Intel AVX" for xyz; _MM_TRANSPOSE4_PS per
// half for xyzw.) Lane k holds point k, as with Highway's.

namespace detail {
HWY_INLINE __m256 LoadHalves(const float* HWY_RESTRICT lo, const float* HWY_RESTRICT hi) {
  return _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(lo)), _mm_loadu_ps(hi), 1);
}
HWY_INLINE void StoreHalves(__m256 v, float* HWY_RESTRICT lo, float* HWY_RESTRICT hi) {
  _mm_storeu_ps(lo, _mm256_castps256_ps128(v));
  _mm_storeu_ps(hi, _mm256_extractf128_ps(v, 1));
}
}  // namespace detail

HWY_INLINE void LoadXyz(DF, const float* HWY_RESTRICT p, VF& x, VF& y, VF& z) {
  const __m256 m03 = detail::LoadHalves(p, p + 12);  // points 0, 1.3 | 4, 5.3
  const __m256 m14 = detail::LoadHalves(p + 4, p + 16);
  const __m256 m25 = detail::LoadHalves(p + 8, p + 20);
  const __m256 xy = _mm256_shuffle_ps(m14, m25, _MM_SHUFFLE(2, 1, 3, 2));
  const __m256 yz = _mm256_shuffle_ps(m03, m14, _MM_SHUFFLE(1, 0, 2, 1));
  x = VF{_mm256_shuffle_ps(m03, xy, _MM_SHUFFLE(2, 0, 3, 0))};
  y = VF{_mm256_shuffle_ps(yz, xy, _MM_SHUFFLE(3, 1, 2, 0))};
  z = VF{_mm256_shuffle_ps(yz, m25, _MM_SHUFFLE(3, 0, 3, 1))};
}

HWY_INLINE void StoreXyz(DF, VF x, VF y, VF z, float* HWY_RESTRICT p) {
  const __m256 rxy = _mm256_shuffle_ps(x.raw, y.raw, _MM_SHUFFLE(2, 0, 2, 0));
  const __m256 ryz = _mm256_shuffle_ps(y.raw, z.raw, _MM_SHUFFLE(3, 1, 3, 1));
  const __m256 rzx = _mm256_shuffle_ps(z.raw, x.raw, _MM_SHUFFLE(3, 1, 2, 0));
  detail::StoreHalves(_mm256_shuffle_ps(rxy, rzx, _MM_SHUFFLE(2, 0, 2, 0)), p, p + 12);
  detail::StoreHalves(_mm256_shuffle_ps(ryz, rxy, _MM_SHUFFLE(3, 1, 2, 0)), p + 4, p + 16);
  detail::StoreHalves(_mm256_shuffle_ps(rzx, ryz, _MM_SHUFFLE(3, 1, 3, 1)), p + 8, p + 20);
}

HWY_INLINE void LoadXyzw(DF, const float* HWY_RESTRICT p, VF& x, VF& y, VF& z, VF& w) {
  const __m256 a = detail::LoadHalves(p, p + 16), b = detail::LoadHalves(p + 4, p + 20);
  const __m256 c = detail::LoadHalves(p + 8, p + 24), e = detail::LoadHalves(p + 12, p + 28);
  const __m256 t0 = _mm256_unpacklo_ps(a, b), t1 = _mm256_unpacklo_ps(c, e);  // x x y y
  const __m256 t2 = _mm256_unpackhi_ps(a, b), t3 = _mm256_unpackhi_ps(c, e);  // z z w w
  x = VF{_mm256_castpd_ps(_mm256_unpacklo_pd(_mm256_castps_pd(t0), _mm256_castps_pd(t1)))};
  y = VF{_mm256_castpd_ps(_mm256_unpackhi_pd(_mm256_castps_pd(t0), _mm256_castps_pd(t1)))};
  z = VF{_mm256_castpd_ps(_mm256_unpacklo_pd(_mm256_castps_pd(t2), _mm256_castps_pd(t3)))};
  w = VF{_mm256_castpd_ps(_mm256_unpackhi_pd(_mm256_castps_pd(t2), _mm256_castps_pd(t3)))};
}

HWY_INLINE void StoreXyzw(DF, VF x, VF y, VF z, VF w, float* HWY_RESTRICT p) {
  const __m256d t0 = _mm256_castps_pd(_mm256_unpacklo_ps(x.raw, y.raw));  // x y x y
  const __m256d t1 = _mm256_castps_pd(_mm256_unpackhi_ps(x.raw, y.raw));
  const __m256d t2 = _mm256_castps_pd(_mm256_unpacklo_ps(z.raw, w.raw));  // z w z w
  const __m256d t3 = _mm256_castps_pd(_mm256_unpackhi_ps(z.raw, w.raw));
  detail::StoreHalves(_mm256_castpd_ps(_mm256_unpacklo_pd(t0, t2)), p, p + 16);
  detail::StoreHalves(_mm256_castpd_ps(_mm256_unpackhi_pd(t0, t2)), p + 4, p + 20);
  detail::StoreHalves(_mm256_castpd_ps(_mm256_unpacklo_pd(t1, t3)), p + 8, p + 24);
  detail::StoreHalves(_mm256_castpd_ps(_mm256_unpackhi_pd(t1, t3)), p + 12, p + 28);
}

#else

HWY_INLINE void LoadXyz(DF d, const float* HWY_RESTRICT p, VF& x, VF& y, VF& z) {
  hn::LoadInterleaved3(d, p, x, y, z);
}
HWY_INLINE void StoreXyz(DF d, VF x, VF y, VF z, float* HWY_RESTRICT p) {
  hn::StoreInterleaved3(x, y, z, d, p);
}
HWY_INLINE void LoadXyzw(DF d, const float* HWY_RESTRICT p, VF& x, VF& y, VF& z, VF& w) {
  hn::LoadInterleaved4(d, p, x, y, z, w);
}
HWY_INLINE void StoreXyzw(DF d, VF x, VF y, VF z, VF w, float* HWY_RESTRICT p) {
  hn::StoreInterleaved4(x, y, z, w, d, p);
}

#endif

// ---------------------------------------------------------------- the reference's expressions

// cross3: (a.y b.z - b.y a.z, a.z b.x - b.z a.x, a.x b.y - b.x a.y).
HWY_INLINE void Cross(VF ax, VF ay, VF az, VF bx, VF by, VF bz, VF& cx, VF& cy, VF& cz) {
  cx = ay * bz - by * az;
  cy = az * bx - bz * ax;
  cz = ax * by - bx * ay;
}

// dot3 / dot4, summed left to right.
HWY_INLINE VF Dot3(VF ax, VF ay, VF az, VF bx, VF by, VF bz) {
  return (ax * bx + ay * by) + az * bz;
}
HWY_INLINE VF Dot4(VF ax, VF ay, VF az, VF aw, VF bx, VF by, VF bz, VF bw) {
  return ((ax * bx + ay * by) + az * bz) + aw * bw;
}

// quat_safe_scale's range test for a squared norm.
HWY_INLINE MF InSafeRange(DF d, VF n2) {
  return hn::And(n2 >= hn::Set(d, 1e-30f), n2 <= hn::Set(d, 1e30f));
}

// safeScale: 1 where n2 is in range, else 1 / max |component| (infinite for a zero vector, 0 for
// an infinite one, so the scaled vector is NaN in both cases).
HWY_INLINE VF SafeFactor(DF d, MF inRange, VF x, VF y, VF z, VF w) {
  const VF m = hn::Max(hn::Max(hn::Abs(x), hn::Abs(y)), hn::Max(hn::Abs(z), hn::Abs(w)));
  return hn::IfThenElse(inRange, hn::Set(d, 1.0f), hn::Set(d, 1.0f) / m);
}

// q scaled by safeScale(dot4(q, q), q), and its squared norm dot4(s, s). When every lane is in
// range the factor is 1 and s == q exactly, so skipping the multiplication changes no bit.
HWY_INLINE VF SafeScaled4(DF d, VF& x, VF& y, VF& z, VF& w) {
  const VF n2 = Dot4(x, y, z, w, x, y, z, w);
  const MF ok = InSafeRange(d, n2);
  if (HWY_LIKELY(hn::AllTrue(d, ok))) return n2;
  const VF f = SafeFactor(d, ok, x, y, z, w);
  x = x * f;
  y = y * f;
  z = z * f;
  w = w * f;
  return Dot4(x, y, z, w, x, y, z, w);
}

HWY_INLINE VF SafeScaled3(DF d, VF& x, VF& y, VF& z) {
  const VF n2 = Dot3(x, y, z, x, y, z);
  const MF ok = InSafeRange(d, n2);
  if (HWY_LIKELY(hn::AllTrue(d, ok))) return n2;
  const VF f = SafeFactor(d, ok, x, y, z, hn::Zero(d));
  x = x * f;
  y = y * f;
  z = z * f;
  return Dot3(x, y, z, x, y, z);
}

// q/|q| as a reciprocal times q: the reference divides each component instead, which rounds the
// components differently but points the same way (the reciprocal's rounding is common to all
// four); | |q| - 1 | <= 2.5 eps instead of 1.5. Zero or non-finite q -> NaN.
HWY_INLINE void Normalize4(DF d, VF& x, VF& y, VF& z, VF& w) {
  const VF n2 = SafeScaled4(d, x, y, z, w);
  const VF inv = hn::Set(d, 1.0f) / hn::Sqrt(n2);
  x = x * inv;
  y = y * inv;
  z = z * inv;
  w = w * inv;
}

// ---------------------------------------------------------------- trigonometry

// c[0] z^(N-1) + ... + c[N-1] by Horner's rule, (c[0] z + c[1]) z + ... (x - c and x + (-c)
// round the same, so the reference's subtractions of constants are additions of negatives).
template <class D, std::size_t N>
HWY_INLINE hn::Vec<D> Horner(D d, hn::Vec<D> z, const hn::TFromD<D> (&c)[N]) {
  hn::Vec<D> p = hn::Set(d, c[0]);
  for (std::size_t i = 1; i < N; ++i) p = p * z + hn::Set(d, c[i]);
  return p;
}

// Arguments beyond this take the scalar path: the Cody-Waite reduction below is exact for
// |x| / (pi/2) < 2^16 (j * kPio2Hi then fits 49 bits).
inline constexpr float kReduceLimit = 1e5f;

// sin, cos and 1 - cos of x (double lanes, |x| <= kReduceLimit): x = j pi/2 + r with
// |r| <= pi/4 (pi/2 in two parts, fdlibm's pio2_1 and pio2_1t, so r is exact to ~1e-20), then
// Taylor polynomials in r (truncation < 1e-11 relative), so rounded to float the results are
// within 0.51 ULP. 1 - cos is taken from its own series near 0, where 1 - cos would cancel.
template <class DD>
HWY_INLINE void SinCosOmcDouble(DD dd, hn::Vec<DD> x, hn::Vec<DD>& s, hn::Vec<DD>& c,
                                hn::Vec<DD>& omc) {
  using VD = hn::Vec<DD>;
  const hn::RebindToSigned<DD> di;
  const VD kMagic = hn::Set(dd, 6755399441055744.0);  // 1.5 * 2^52: adding it rounds to integer
  const VD shifted = x * hn::Set(dd, 0.63661977236758134308) + kMagic;
  const VD j = shifted - kMagic;
  const auto q = hn::BitCast(di, shifted);  // low bits: j mod 4 (also for negative j)
  const VD r = (x - j * hn::Set(dd, 1.57079632673412561417e+00)) -
               j * hn::Set(dd, 6.07710050650619224932e-11);
  const VD z = r * r;
  const VD ps = Horner(dd, z,
                       {-2.5052108385441719e-8, 2.7557319223985891e-6, -1.9841269841269841e-4,
                        8.3333333333333333e-3, -1.6666666666666667e-1});
  const VD sr = r + (r * z) * ps;
  const VD pc = Horner(dd, z,
                       {-2.0876756987868099e-9, 2.7557319223985891e-7, -2.4801587301587302e-5,
                        1.3888888888888889e-3, -4.1666666666666667e-2, 0.5});
  const VD omcr = z * pc;  // 1 - cos r
  const VD cr = hn::Set(dd, 1.0) - omcr;
  const auto odd = hn::RebindMask(dd, hn::TestBit(q, hn::Set(di, 1)));
  const auto half = hn::RebindMask(dd, hn::TestBit(q, hn::Set(di, 2)));
  const auto quadrant0 = hn::RebindMask(dd, hn::And(q, hn::Set(di, 3)) == hn::Zero(di));
  // sin x: S, C, -S, -C; cos x: C, -S, -C, S for j mod 4 = 0, 1, 2, 3.
  const VD sinBase = hn::IfThenElse(odd, cr, sr);
  s = hn::IfThenElse(half, hn::Neg(sinBase), sinBase);
  const VD cosBase = hn::IfThenElse(odd, sr, cr);
  c = hn::IfThenElse(hn::Xor(odd, half), hn::Neg(cosBase), cosBase);
  omc = hn::IfThenElse(quadrant0, omcr, hn::Set(dd, 1.0) - c);
}

// The scalar path for lanes beyond kReduceLimit (and +-Inf): the C library in double.
HWY_NOINLINE inline void SinCosOmcLarge(DF d, VF x, VF& s, VF& c, VF& omc) {
  alignas(64) float xs[kMaxLanes], ss[kMaxLanes], cs[kMaxLanes], os[kMaxLanes];
  hn::Store(x, d, xs);
  hn::Store(s, d, ss);
  hn::Store(c, d, cs);
  hn::Store(omc, d, os);
  for (std::size_t i = 0; i < hn::Lanes(d); ++i) {
    if (!(std::abs(xs[i]) > kReduceLimit)) continue;
    const double v = xs[i], h = std::sin(0.5 * v);
    ss[i] = static_cast<float>(std::sin(v));
    cs[i] = static_cast<float>(std::cos(v));
    os[i] = static_cast<float>(2.0 * h * h);
  }
  s = hn::Load(d, ss);
  c = hn::Load(d, cs);
  omc = hn::Load(d, os);
}

// sin x, cos x and 1 - cos x of float lanes, each within 0.51 ULP (|x| <= kReduceLimit; beyond,
// the C library's double sin/cos rounded to float). NaN -> NaN, +-Inf -> NaN.
HWY_INLINE void SinCosOmc(DF d, VF x, VF& s, VF& c, VF& omc) {
#if HWY_TARGET == HWY_SCALAR
  const hn::Rebind<double, DF> dd;
  hn::Vec<decltype(dd)> sd, cd, od;
  SinCosOmcDouble(dd, hn::PromoteTo(dd, x), sd, cd, od);
  s = hn::DemoteTo(d, sd);
  c = hn::DemoteTo(d, cd);
  omc = hn::DemoteTo(d, od);
#else
  const hn::Half<DF> dh;
  const hn::Rebind<double, decltype(dh)> dd;
  hn::Vec<decltype(dd)> sl, cl, ol, su, cu, ou;
  SinCosOmcDouble(dd, hn::PromoteTo(dd, hn::LowerHalf(dh, x)), sl, cl, ol);
  SinCosOmcDouble(dd, hn::PromoteTo(dd, hn::UpperHalf(dh, x)), su, cu, ou);
  s = hn::Combine(d, hn::DemoteTo(dh, su), hn::DemoteTo(dh, sl));
  c = hn::Combine(d, hn::DemoteTo(dh, cu), hn::DemoteTo(dh, cl));
  omc = hn::Combine(d, hn::DemoteTo(dh, ou), hn::DemoteTo(dh, ol));
#endif
  if (HWY_UNLIKELY(!hn::AllFalse(d, hn::Abs(x) > hn::Set(d, kReduceLimit)))) {
    SinCosOmcLarge(d, x, s, c, omc);
  }
}

// sin x alone, as SinCosOmc (the compiler drops the unused cos and 1 - cos).
template <class DD>
HWY_INLINE hn::Vec<DD> SinDouble(DD dd, hn::Vec<DD> x) {
  hn::Vec<DD> s, c, omc;
  SinCosOmcDouble(dd, x, s, c, omc);
  return s;
}

HWY_NOINLINE inline VF SinLarge(DF d, VF x, VF s) {
  alignas(64) float xs[kMaxLanes], ss[kMaxLanes];
  hn::Store(x, d, xs);
  hn::Store(s, d, ss);
  for (std::size_t i = 0; i < hn::Lanes(d); ++i) {
    if (std::abs(xs[i]) > kReduceLimit) ss[i] = static_cast<float>(std::sin(double(xs[i])));
  }
  return hn::Load(d, ss);
}

// sin x of float lanes, for the slerp weights. Lanes with |x| <= pi/2 (all of them when
// interpolating on a shortest path) take the Taylor series to x^13 in float, without reduction:
// <= 2.04 ULP (5e7 random arguments against long double; the double-precision path below is
// 0.51 ULP but takes twice the instructions, and slerp's measured angle error moved from 7.6e-8
// to 8.5e-8 rad, see tests/cpufast_test.cpp). The other lanes take the reduction of SinCosOmc
// (0.51 ULP), and |x| > kReduceLimit the C library. Which path a lane takes depends on its own
// x only, so results do not depend on the neighbouring lanes.
HWY_INLINE VF Sin(DF d, VF x) {
  const MF nearZero = hn::Abs(x) <= hn::Set(d, 1.57079632679489661923f);
  const VF z = x * x;
  const VF p = Horner(d, z,
                      {1.6059043836821613e-10f, -2.5052108385441719e-8f, 2.7557319223985891e-6f,
                       -1.9841269841269841e-4f, 8.3333333333333333e-3f, -1.6666666666666667e-1f});
  const VF s = x + (x * z) * p;
  if (HWY_LIKELY(hn::AllTrue(d, nearZero))) return s;
#if HWY_TARGET == HWY_SCALAR
  const hn::Rebind<double, DF> dd;
  VF r = hn::DemoteTo(d, SinDouble(dd, hn::PromoteTo(dd, x)));
#else
  const hn::Half<DF> dh;
  const hn::Rebind<double, decltype(dh)> dd;
  const auto xl = hn::PromoteTo(dd, hn::LowerHalf(dh, x)),
             xu = hn::PromoteTo(dd, hn::UpperHalf(dh, x));
  VF r = hn::Combine(d, hn::DemoteTo(dh, SinDouble(dd, xu)), hn::DemoteTo(dh, SinDouble(dd, xl)));
#endif
  if (HWY_UNLIKELY(!hn::AllFalse(d, hn::Abs(x) > hn::Set(d, kReduceLimit)))) r = SinLarge(d, x, r);
  return hn::IfThenElse(nearZero, s, r);
}

// quat_atan_core: atan z for |z| <= tan(pi/8), Cephes' atanf polynomial, as in quat.glsl.
HWY_INLINE VF AtanCore(DF d, VF z) {
  const VF z2 = z * z;
  const VF p =
      Horner(d, z2, {8.05374449538e-2f, -1.38776856032e-1f, 1.99777106478e-1f, -3.33329491539e-1f});
  return z + z * z2 * p;
}

// quat_atan2_nonneg (atan2 for y, x >= 0, in [0, pi/2]; atan2(0, 0) = 0) with the same
// polynomial and one division instead of two: for min/max > tan(pi/8) the reference reduces
// z = y/x by (z - 1)/(z + 1) = (y - x)/(y + x), which is computed here directly, and the case
// y > x, pi/2 - (pi/4 + atan_core((x - y)/(x + y))), is pi/4 + atan_core((y - x)/(y + x)) since
// the core is odd. Fewer roundings than the reference; the same bound (<= 3.5 ULP).
HWY_INLINE VF Atan2NonNegative(DF d, VF y, VF x) {
  const VF lo = hn::Min(y, x), hi = hn::Max(y, x);
  const MF mid = lo > hn::Set(d, 0.41421356237f) * hi;
  const VF num = hn::IfThenElse(mid, y - x, lo);
  const VF den = hn::IfThenElse(mid, y + x, hi);
  const VF core = AtanCore(d, num / den);
  const VF pi4 = hn::Set(d, 0.78539816339744830962f);
  const VF pi2 = hn::Set(d, 1.57079632679489661923f);
  const VF a = hn::IfThenElse(mid, pi4 + core, hn::IfThenElse(y <= x, core, pi2 - core));
  return hn::IfThenElse(hi == hn::Zero(d), hn::Zero(d), a);
}

// ---------------------------------------------------------------- loops

// Calls block(i) for every whole vector of elements in [begin, end) and tail(i, count) for the
// rest (count < Lanes). Tails run the same vector code on a copy padded with zeros, so every
// element gets the same bits wherever it sits.
template <class Block, class Tail>
HWY_INLINE void ForEachVector(DF d, std::size_t begin, std::size_t end, const Block& block,
                              const Tail& tail) {
  const std::size_t n = hn::Lanes(d);
  std::size_t i = begin;
  for (; i + n <= end; i += n) block(i);
  if (i < end) tail(i, end - i);
}

// As ForEachVector, with blockK(i) doing kUnroll whole vectors at a time first: kernels whose
// chain of dependent operations is long (divisions, square roots, polynomials) interleave the
// stages of independent vectors so that out-of-order execution can overlap them.
template <int kUnroll, class BlockK, class Block, class Tail>
HWY_INLINE void ForEachVectorUnrolled(DF d, std::size_t begin, std::size_t end,
                                      const BlockK& blockK, const Block& block, const Tail& tail) {
  const std::size_t n = hn::Lanes(d);
  std::size_t i = begin;
  for (; i + kUnroll * n <= end; i += kUnroll * n) blockK(i);
  ForEachVector(d, i, end, block, tail);
}

}  // namespace vkrot::cpufast::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#endif  // VKROT_CPUFAST_MATH_INL_H_
