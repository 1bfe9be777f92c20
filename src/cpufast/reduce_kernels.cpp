// The CPU fast path's reductions (cpufast/reduce.hpp), compiled once per SIMD target by
// Highway's foreach_target: each record's terms in float with the reference's operations
// (ref::meanSumsDouble, ref::pairsSumsDouble) on whole float vectors; in each lane the terms of
// four consecutive vectors (kFloatRun) added pairwise in float, that sum widened to double and
// added into double lanes; one block per task, its partial record written in double. Widening
// every term (the previous scheme) made the widening and the double additions the bottleneck;
// the accumulation bound is in reduce.hpp.
//
// The loops over the 11 / 18 sums are unrolled by pragma: without it GCC kept the arrays of
// vectors on the stack (a load and a store per sum and vector).
#include <array>
#include <cstddef>
#include <limits>

#include "cpufast/reduce.hpp"
#include "vkrot/reference_reduce.hpp"

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "cpufast/reduce_kernels.cpp"
#include "hwy/foreach_target.h"  // IWYU pragma: keep
#include "hwy/highway.h"

HWY_BEFORE_NAMESPACE();
namespace vkrot::cpufast::HWY_NAMESPACE {
namespace {
namespace hn = hwy::HWY_NAMESPACE;

// Whole float vectors for the terms; double lanes (half as many) for the sums.
using DF = hn::ScalableTag<float>;
using VF = hn::Vec<DF>;
using MF = hn::Mask<DF>;
#if HWY_TARGET == HWY_SCALAR
using DD = hn::Rebind<double, DF>;
#else
using DD = hn::Rebind<double, hn::Half<DF>>;
#endif
using VD = hn::Vec<DD>;

// Float vectors of terms added in float before they are widened to double: 4, pairwise
// ((t0 + t1) + (t2 + t3)), so each term is in at most two float roundings (<= 2 eps + eps^2 of
// sum |t|) and the widening and the double additions, the costly part, are done once per four
// vectors. (Two vectors, one rounding, measured 23-30% slower for the mean and 13-15% for the
// pairs on one thread in cache; four summed one after another would be three roundings.)
constexpr std::size_t kFloatRun = 4;

// acc + every lane of t, widened exactly (the two halves' sum rounds once in double).
HWY_INLINE VD AddWidened(VD acc, VF t) {
  const DD dd;
#if HWY_TARGET == HWY_SCALAR
  return hn::Add(acc, hn::PromoteTo(dd, t));
#else
  const hn::Half<DF> dh;
  return hn::Add(acc, hn::Add(hn::PromoteTo(dd, hn::LowerHalf(dh, t)), hn::PromoteTo(dd, hn::UpperHalf(dh, t))));
#endif
}

template <std::size_t N>
struct Sums {
  std::array<VD, N> v;
  Sums() { v.fill(hn::Zero(DD())); }
  // Adds kFloatRun vectors of terms (run[k]: their float sum for sum k) in double.
  HWY_INLINE void add(const std::array<VF, N>& run) {
#pragma GCC unroll 32
    for (std::size_t k = 0; k < N; ++k) v[k] = AddWidened(v[k], run[k]);
  }
  void store(double* out) const {
    const DD dd;
    for (std::size_t k = 0; k < N; ++k) out[k] += hn::GetLane(hn::SumOfLanes(dd, v[k]));
  }
};

HWY_INLINE MF Finite(DF d, VF x) { return hn::Le(hn::Abs(x), hn::Set(d, std::numeric_limits<float>::max())); }

// Accumulates the terms of vector r of a run into the float run pairwise: run = t0 + t1, then
// pair = t2 + t3 and run += pair (each term is in at most two float roundings).
template <std::size_t N>
HWY_INLINE void Accumulate(std::size_t r, const std::array<VF, N>& t, std::array<VF, N>& run,
                           std::array<VF, N>& pair) {
#pragma GCC unroll 32
  for (std::size_t k = 0; k < N; ++k) {
    if (r == 0) run[k] = t[k];
    if (r == 1) run[k] = hn::Add(run[k], t[k]);
    if (r == 2) pair[k] = t[k];
    if (r == 3) run[k] = hn::Add(run[k], hn::Add(pair[k], t[k]));
  }
}

// The 11 float terms of ref::meanSumsDouble for one vector of quaternions at q (weights at w):
// f = w / n2 and the ten products as the reference computes them, zero for a record it leaves out
// (counted in bad).
template <bool kWeighted>
HWY_INLINE void MeanTerms(DF d, const float* HWY_RESTRICT q, const float* HWY_RESTRICT w,
                          std::array<VF, 11>& t, std::size_t& bad) {
  VF x, y, z, qw;
  hn::LoadInterleaved4(d, q, x, y, z, qw);
  VF wt = kWeighted ? hn::LoadU(d, w) : hn::Set(d, 1.0f);
  const VF n2 = x * x + y * y + z * z + qw * qw;
  VF f = wt / n2;
  const MF valid = hn::And(hn::And(hn::Gt(n2, hn::Zero(d)), Finite(d, n2)),
                           hn::And(hn::And(hn::Ge(wt, hn::Zero(d)), Finite(d, wt)), Finite(d, f)));
  if (HWY_UNLIKELY(!hn::AllTrue(d, valid))) {
    bad += hn::CountTrue(d, hn::Not(valid));
    // Zero inputs (not only f) where left out: 0 * inf would be NaN.
    f = hn::IfThenElseZero(valid, f);
    x = hn::IfThenElseZero(valid, x), y = hn::IfThenElseZero(valid, y);
    z = hn::IfThenElseZero(valid, z), qw = hn::IfThenElseZero(valid, qw);
    wt = hn::IfThenElseZero(valid, wt);
  }
  const VF fx = f * x, fy = f * y, fz = f * z, fw = f * qw;
  t = {fx * x, fx * y, fx * z, fx * qw, fy * y, fy * z, fy * qw, fz * z, fz * qw, fw * qw, wt};
}

// ref::meanSumsDouble over [0, n) of one block: the terms of kFloatRun vectors of records added
// in float, then in double lanes; the records past the last whole run by the reference.
template <bool kWeighted>
void MeanBlock(const float* HWY_RESTRICT q, const float* HWY_RESTRICT w, std::size_t n, double* out) {
  const DF d;
  const std::size_t lanes = hn::Lanes(d);
  Sums<11> s;
  std::size_t bad = 0;
  std::size_t i = 0;
  for (; i + kFloatRun * lanes <= n; i += kFloatRun * lanes) {
    std::array<VF, 11> run, pair, t;
#pragma GCC unroll 4
    for (std::size_t r = 0; r < kFloatRun; ++r) {
      const std::size_t e = i + r * lanes;
      MeanTerms<kWeighted>(d, q + 4 * e, kWeighted ? w + e : nullptr, t, bad);
      Accumulate(r, t, run, pair);
    }
    s.add(run);
  }
  s.store(out);
  out[11] += static_cast<double>(bad);
  ref::meanSumsDouble(q + 4 * i, kWeighted ? w + i : nullptr, n - i, out);
}

// The 18 float terms of ref::pairsSumsDouble for one vector of pairs (stride 3 or 4 floats per
// point), zero for a pair it leaves out (counted in bad).
template <unsigned kStride, bool kWeighted>
HWY_INLINE void PairTerms(DF d, const float* HWY_RESTRICT a, const float* HWY_RESTRICT b,
                          const float* HWY_RESTRICT w, const VF (&oa)[3], const VF (&ob)[3],
                          std::array<VF, 18>& t, std::size_t& bad) {
  VF ax, ay, az, bx, by, bz;
  if constexpr (kStride == 4) {
    VF unused;
    hn::LoadInterleaved4(d, a, ax, ay, az, unused);
    hn::LoadInterleaved4(d, b, bx, by, bz, unused);
  } else {
    hn::LoadInterleaved3(d, a, ax, ay, az);
    hn::LoadInterleaved3(d, b, bx, by, bz);
  }
  ax = ax - oa[0], ay = ay - oa[1], az = az - oa[2];
  bx = bx - ob[0], by = by - ob[1], bz = bz - ob[2];
  VF wt = kWeighted ? hn::LoadU(d, w) : hn::Set(d, 1.0f);
  VF wax = wt * ax, way = wt * ay, waz = wt * az;
  VF aa = wax * ax + way * ay + waz * az;
  VF bb = wt * (bx * bx + by * by + bz * bz);
  const VF ab = wax * bx + way * by + waz * bz;
  const MF valid = hn::And(hn::And(hn::Ge(wt, hn::Zero(d)), Finite(d, wt)),
                           hn::And(hn::And(Finite(d, aa), Finite(d, bb)), Finite(d, ab)));
  if (HWY_UNLIKELY(!hn::AllTrue(d, valid))) {
    bad += hn::CountTrue(d, hn::Not(valid));
    wt = hn::IfThenElseZero(valid, wt);
    ax = hn::IfThenElseZero(valid, ax), ay = hn::IfThenElseZero(valid, ay), az = hn::IfThenElseZero(valid, az);
    bx = hn::IfThenElseZero(valid, bx), by = hn::IfThenElseZero(valid, by), bz = hn::IfThenElseZero(valid, bz);
    // Recomputed from the zeroed inputs: the same bits where valid.
    wax = wt * ax, way = wt * ay, waz = wt * az;
    aa = wax * ax + way * ay + waz * az;
    bb = wt * (bx * bx + by * by + bz * bz);
  }
  t = {wt,       wax,      way,      waz,      wt * bx,  wt * by,  wt * bz,  aa,       wax * bx,
       wax * by, wax * bz, way * bx, way * by, way * bz, waz * bx, waz * by, waz * bz, bb};
}

// ref::pairsSumsDouble over [0, n) of one block, as MeanBlock.
template <unsigned kStride, bool kWeighted>
void PairsBlock(const float* HWY_RESTRICT a, const float* HWY_RESTRICT b, const float* HWY_RESTRICT w,
                std::size_t n, const float* offA, const float* offB, double* out) {
  const DF d;
  const std::size_t lanes = hn::Lanes(d);
  const VF oa[3] = {hn::Set(d, offA[0]), hn::Set(d, offA[1]), hn::Set(d, offA[2])};
  const VF ob[3] = {hn::Set(d, offB[0]), hn::Set(d, offB[1]), hn::Set(d, offB[2])};
  Sums<18> s;
  std::size_t bad = 0;
  std::size_t i = 0;
  for (; i + kFloatRun * lanes <= n; i += kFloatRun * lanes) {
    std::array<VF, 18> run, pair, t;
#pragma GCC unroll 4
    for (std::size_t r = 0; r < kFloatRun; ++r) {
      const std::size_t e = i + r * lanes;
      PairTerms<kStride, kWeighted>(d, a + kStride * e, b + kStride * e, kWeighted ? w + e : nullptr, oa, ob, t,
                                    bad);
      Accumulate(r, t, run, pair);
    }
    s.add(run);
  }
  s.store(out);
  out[18] += static_cast<double>(bad);
  ref::pairsSumsDouble(a + kStride * i, b + kStride * i, kStride, kWeighted ? w + i : nullptr, n - i, offA, offB,
                       out);
}

}  // namespace

void MeanPartialsRange(const float* q, const float* w, std::size_t blockSize, std::size_t begin,
                       std::size_t end, double* partials) {
  for (std::size_t i = begin; i < end; ++i) {
    std::array<double, ref::kMeanSums> s{};
    const std::size_t first = i * blockSize;
    if (w) {
      MeanBlock<true>(q + 4 * first, w + first, blockSize, s.data());
    } else {
      MeanBlock<false>(q + 4 * first, nullptr, blockSize, s.data());
    }
    for (std::size_t j = 0; j < ref::kMeanSums; ++j) partials[i * ref::kMeanSums + j] = s[j];
  }
}

void PairPartialsRange(const float* a, const float* b, unsigned stride, const float* w,
                       std::size_t blockSize, const float* offsetA, const float* offsetB,
                       std::size_t begin, std::size_t end, double* partials) {
  for (std::size_t i = begin; i < end; ++i) {
    std::array<double, ref::kPairSums> s{};
    const std::size_t first = i * blockSize;
    const float* pa = a + stride * first;
    const float* pb = b + stride * first;
    const float* pw = w ? w + first : nullptr;
    if (stride == 4) {
      (w ? PairsBlock<4, true> : PairsBlock<4, false>)(pa, pb, pw, blockSize, offsetA, offsetB, s.data());
    } else {
      (w ? PairsBlock<3, true> : PairsBlock<3, false>)(pa, pb, pw, blockSize, offsetA, offsetB, s.data());
    }
    for (std::size_t j = 0; j < ref::kPairSums; ++j) partials[i * ref::kPairSums + j] = s[j];
  }
}

}  // namespace vkrot::cpufast::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace vkrot::cpufast {

HWY_EXPORT(MeanPartialsRange);
HWY_EXPORT(PairPartialsRange);

void meanPartials(ThreadPool& pool, const float* q, const float* w, std::size_t blocks,
                  std::size_t blockSize, double* partials) {
  pool.parallelFor(blocks, 1, [&](std::size_t begin, std::size_t end) {
    HWY_DYNAMIC_DISPATCH(MeanPartialsRange)(q, w, blockSize, begin, end, partials);
  });
}

void pairPartials(ThreadPool& pool, const float* a, const float* b, unsigned stride, const float* w,
                  std::size_t blocks, std::size_t blockSize, const float* offsetA,
                  const float* offsetB, double* partials) {
  pool.parallelFor(blocks, 1, [&](std::size_t begin, std::size_t end) {
    HWY_DYNAMIC_DISPATCH(PairPartialsRange)(a, b, stride, w, blockSize, offsetA, offsetB, begin, end, partials);
  });
}

}  // namespace vkrot::cpufast
#endif  // HWY_ONCE
