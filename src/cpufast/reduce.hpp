// The CPU fast path's reductions (mean rotation, alignment): the partial records of
// reduce_mean.comp / reduce_pairs.comp, each block's float terms added in double, blocks spread
// over the pool.
#pragma once

#include <cstddef>

#include "cpufast/thread_pool.hpp"

namespace vkrot::cpufast {

// blocks records of blockSize quaternions (xyzw) and weights (nullptr: all 1) -> partials
// (ref::kMeanSums floats per block).
void meanPartials(ThreadPool& pool, const float* q, const float* w, std::size_t blocks,
                  std::size_t blockSize, float* partials);

// The same for point pairs (stride 3 or 4) shifted by the offsets (ref::kPairSums floats per block).
void pairPartials(ThreadPool& pool, const float* a, const float* b, unsigned stride, const float* w,
                  std::size_t blocks, std::size_t blockSize, const float* offsetA,
                  const float* offsetB, float* partials);

}  // namespace vkrot::cpufast
