// The CPU fast path's reductions (mean rotation, alignment): the partial records of
// reduce_mean.comp / reduce_pairs.comp, blocks spread over the pool (one block per task, so the
// partials are the same bits for any thread count).
//
// Accumulation bound (eps = 2^-24): each partial entry is within (2 eps + 2^-36) sum |t| of the
// exact sum of the block's float terms t (the reference's terms, bit for bit). In each SIMD lane
// the terms of four consecutive vectors are added pairwise in float, (t0 + t1) + (t2 + t3): each
// term goes through two roundings, <= (2 eps + eps^2) sum |t|; that sum is widened exactly and
// added in double (a block of B <= 2^14 records is at most B + 1 double additions per lane and
// the lanes' sum: <= (B + 5) 2^-53 <= 2^-38 of sum |t|); the partial record is in double (no
// rounding to float, unlike the device's). The previous scheme (every term widened, the record
// rounded to float) was eps + 2^-38; Kahan in float (the device, the reference) is
// 2 eps + O(64 eps^2) and the record's float is the Kahan sum itself.
#pragma once

#include <cstddef>

#include "cpufast/thread_pool.hpp"

namespace vkrot::cpufast {

// blocks records of blockSize quaternions (xyzw) and weights (nullptr: all 1) -> partials
// (ref::kMeanSums doubles per block: the device records in double, so no rounding to float).
void meanPartials(ThreadPool& pool, const float* q, const float* w, std::size_t blocks,
                  std::size_t blockSize, double* partials);

// The same for point pairs (stride 3 or 4) shifted by the offsets (ref::kPairSums doubles per block).
void pairPartials(ThreadPool& pool, const float* a, const float* b, unsigned stride, const float* w,
                  std::size_t blocks, std::size_t blockSize, const float* offsetA,
                  const float* offsetB, double* partials);

}  // namespace vkrot::cpufast
