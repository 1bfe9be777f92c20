// The CPU fast path's reductions (cpufast/reduce.hpp), compiled once per SIMD target by
// Highway's foreach_target: each record's terms in float with the reference's operations
// (ref::meanSumsDouble, ref::pairsSumsDouble), added in double lanes, one block per task.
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

// Double lanes, and floats with as many lanes: each float term is widened and added exactly.
using DD = hn::ScalableTag<double>;
using VD = hn::Vec<DD>;
using DH = hn::Rebind<float, DD>;
using VH = hn::Vec<DH>;
using MH = hn::Mask<DH>;

template <std::size_t N>
struct Sums {
  std::array<VD, N> v;
  explicit Sums(DD dd) { v.fill(hn::Zero(dd)); }
  // Adds term (zero where !valid) to sum k.
  HWY_INLINE void add(DD dd, std::size_t k, MH valid, VH term) {
    v[k] = hn::Add(v[k], hn::PromoteTo(dd, hn::IfThenElseZero(valid, term)));
  }
  void store(DD dd, double* out) const {
    for (std::size_t k = 0; k < N; ++k) out[k] += hn::GetLane(hn::SumOfLanes(dd, v[k]));
  }
};

HWY_INLINE MH Finite(DH dh, VH x) { return hn::Le(hn::Abs(x), hn::Set(dh, std::numeric_limits<float>::max())); }

// ref::meanSumsDouble over [0, n) of one block: n2, f = w / n2 and the ten products as the
// reference computes them; a record it leaves out counts in slot 11.
void MeanBlock(const float* HWY_RESTRICT q, const float* HWY_RESTRICT w, std::size_t n, double* out) {
  const DD dd;
  const DH dh;
  const std::size_t lanes = hn::Lanes(dd);
  Sums<ref::kMeanSums> s(dd);
  const VH zero = hn::Zero(dh), one = hn::Set(dh, 1.0f);
  std::size_t i = 0;
  for (; i + lanes <= n; i += lanes) {
    VH x, y, z, qw;
    hn::LoadInterleaved4(dh, q + 4 * i, x, y, z, qw);
    const VH wt = w ? hn::LoadU(dh, w + i) : one;
    const VH n2 = x * x + y * y + z * z + qw * qw;
    const VH f = wt / n2;
    const MH valid = hn::And(hn::And(hn::Gt(n2, zero), Finite(dh, n2)),
                             hn::And(hn::And(hn::Ge(wt, zero), Finite(dh, wt)), Finite(dh, f)));
    const VH fx = f * x, fy = f * y, fz = f * z, fw = f * qw;
    s.add(dd, 0, valid, fx * x);
    s.add(dd, 1, valid, fx * y);
    s.add(dd, 2, valid, fx * z);
    s.add(dd, 3, valid, fx * qw);
    s.add(dd, 4, valid, fy * y);
    s.add(dd, 5, valid, fy * z);
    s.add(dd, 6, valid, fy * qw);
    s.add(dd, 7, valid, fz * z);
    s.add(dd, 8, valid, fz * qw);
    s.add(dd, 9, valid, fw * qw);
    s.add(dd, 10, valid, wt);
    s.add(dd, 11, hn::Not(valid), one);
  }
  s.store(dd, out);
  ref::meanSumsDouble(q + 4 * i, w ? w + i : nullptr, n - i, out);
}

// ref::pairsSumsDouble over [0, n) of one block (stride 3 or 4 floats per point).
void PairsBlock(const float* HWY_RESTRICT a, const float* HWY_RESTRICT b, unsigned stride,
                const float* HWY_RESTRICT w, std::size_t n, const float* oa, const float* ob,
                double* out) {
  const DD dd;
  const DH dh;
  const std::size_t lanes = hn::Lanes(dd);
  Sums<ref::kPairSums> s(dd);
  const VH zero = hn::Zero(dh), one = hn::Set(dh, 1.0f);
  const VH oax = hn::Set(dh, oa[0]), oay = hn::Set(dh, oa[1]), oaz = hn::Set(dh, oa[2]);
  const VH obx = hn::Set(dh, ob[0]), oby = hn::Set(dh, ob[1]), obz = hn::Set(dh, ob[2]);
  std::size_t i = 0;
  for (; i + lanes <= n; i += lanes) {
    VH ax, ay, az, bx, by, bz, unused;
    if (stride == 4) {
      hn::LoadInterleaved4(dh, a + 4 * i, ax, ay, az, unused);
      hn::LoadInterleaved4(dh, b + 4 * i, bx, by, bz, unused);
    } else {
      hn::LoadInterleaved3(dh, a + 3 * i, ax, ay, az);
      hn::LoadInterleaved3(dh, b + 3 * i, bx, by, bz);
    }
    ax = ax - oax, ay = ay - oay, az = az - oaz;
    bx = bx - obx, by = by - oby, bz = bz - obz;
    const VH wt = w ? hn::LoadU(dh, w + i) : one;
    const VH wax = wt * ax, way = wt * ay, waz = wt * az;
    const VH aa = wax * ax + way * ay + waz * az;
    const VH bb = wt * (bx * bx + by * by + bz * bz);
    const VH ab = wax * bx + way * by + waz * bz;
    const MH valid = hn::And(hn::And(hn::Ge(wt, zero), Finite(dh, wt)),
                             hn::And(hn::And(Finite(dh, aa), Finite(dh, bb)), Finite(dh, ab)));
    const VH terms[18] = {wt,        wax,       way,       waz,       wt * bx,   wt * by,
                          wt * bz,   aa,        wax * bx,  wax * by,  wax * bz,  way * bx,
                          way * by,  way * bz,  waz * bx,  waz * by,  waz * bz,  bb};
    for (std::size_t k = 0; k < 18; ++k) s.add(dd, k, valid, terms[k]);
    s.add(dd, 18, hn::Not(valid), one);
  }
  s.store(dd, out);
  ref::pairsSumsDouble(a + stride * i, b + stride * i, stride, w ? w + i : nullptr, n - i, oa, ob, out);
}

}  // namespace

void MeanPartialsRange(const float* q, const float* w, std::size_t blockSize, std::size_t begin,
                       std::size_t end, float* partials) {
  for (std::size_t i = begin; i < end; ++i) {
    std::array<double, ref::kMeanSums> s{};
    MeanBlock(q + 4 * i * blockSize, w ? w + i * blockSize : nullptr, blockSize, s.data());
    for (std::size_t j = 0; j < ref::kMeanSums; ++j) partials[i * ref::kMeanSums + j] = static_cast<float>(s[j]);
  }
}

void PairPartialsRange(const float* a, const float* b, unsigned stride, const float* w,
                       std::size_t blockSize, const float* offsetA, const float* offsetB,
                       std::size_t begin, std::size_t end, float* partials) {
  for (std::size_t i = begin; i < end; ++i) {
    std::array<double, ref::kPairSums> s{};
    const std::size_t first = i * blockSize;
    PairsBlock(a + stride * first, b + stride * first, stride, w ? w + first : nullptr, blockSize,
               offsetA, offsetB, s.data());
    for (std::size_t j = 0; j < ref::kPairSums; ++j) partials[i * ref::kPairSums + j] = static_cast<float>(s[j]);
  }
}

}  // namespace vkrot::cpufast::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace vkrot::cpufast {

HWY_EXPORT(MeanPartialsRange);
HWY_EXPORT(PairPartialsRange);

void meanPartials(ThreadPool& pool, const float* q, const float* w, std::size_t blocks,
                  std::size_t blockSize, float* partials) {
  pool.parallelFor(blocks, 1, [&](std::size_t begin, std::size_t end) {
    HWY_DYNAMIC_DISPATCH(MeanPartialsRange)(q, w, blockSize, begin, end, partials);
  });
}

void pairPartials(ThreadPool& pool, const float* a, const float* b, unsigned stride, const float* w,
                  std::size_t blocks, std::size_t blockSize, const float* offsetA,
                  const float* offsetB, float* partials) {
  pool.parallelFor(blocks, 1, [&](std::size_t begin, std::size_t end) {
    HWY_DYNAMIC_DISPATCH(PairPartialsRange)(a, b, stride, w, blockSize, offsetA, offsetB, begin, end, partials);
  });
}

}  // namespace vkrot::cpufast
#endif  // HWY_ONCE
