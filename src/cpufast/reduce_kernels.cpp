// The CPU fast path's reductions: one block per task, its terms in float, added in double.
#include "cpufast/reduce.hpp"

#include <array>

#include "vkrot/reference_reduce.hpp"

namespace vkrot::cpufast {

void meanPartials(ThreadPool& pool, const float* q, const float* w, std::size_t blocks,
                  std::size_t blockSize, float* partials) {
  pool.parallelFor(blocks, 1, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      std::array<double, ref::kMeanSums> s{};
      ref::meanSumsDouble(q + 4 * i * blockSize, w ? w + i * blockSize : nullptr, blockSize, s.data());
      for (std::size_t j = 0; j < ref::kMeanSums; ++j) partials[i * ref::kMeanSums + j] = static_cast<float>(s[j]);
    }
  });
}

void pairPartials(ThreadPool& pool, const float* a, const float* b, unsigned stride, const float* w,
                  std::size_t blocks, std::size_t blockSize, const float* offsetA,
                  const float* offsetB, float* partials) {
  pool.parallelFor(blocks, 1, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      std::array<double, ref::kPairSums> s{};
      const std::size_t first = i * blockSize;
      ref::pairsSumsDouble(a + stride * first, b + stride * first, stride, w ? w + first : nullptr,
                           blockSize, offsetA, offsetB, s.data());
      for (std::size_t j = 0; j < ref::kPairSums; ++j) partials[i * ref::kPairSums + j] = static_cast<float>(s[j]);
    }
  });
}

}  // namespace vkrot::cpufast
