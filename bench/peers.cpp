#include "peers.hpp"

#include <algorithm>
#include <thread>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#define VKROT_PEERS_NAMESPACE peers
#include "peer_loops.inl"

namespace bench::peers {

void streamScale(float* p, std::size_t n, float k) {
  std::size_t i = 0;
#if defined(__SSE2__)
  const __m128 kk = _mm_set1_ps(k);
  for (; i + 16 <= n; i += 16) {
    const __m128 a = _mm_mul_ps(_mm_loadu_ps(p + i), kk);
    const __m128 b = _mm_mul_ps(_mm_loadu_ps(p + i + 4), kk);
    const __m128 c = _mm_mul_ps(_mm_loadu_ps(p + i + 8), kk);
    const __m128 d = _mm_mul_ps(_mm_loadu_ps(p + i + 12), kk);
    _mm_storeu_ps(p + i, a);
    _mm_storeu_ps(p + i + 4, b);
    _mm_storeu_ps(p + i + 8, c);
    _mm_storeu_ps(p + i + 12, d);
  }
#endif
  for (; i < n; ++i) p[i] *= k;
}

void streamScaleThreads(float* p, std::size_t n, float k, unsigned threads, int passes) {
  threads = std::max(1u, threads);
  if (threads == 1) {
    for (int r = 0; r < passes; ++r) streamScale(p, n, k);
    return;
  }
  // Slices start on 64-byte boundaries so that no cache line is shared between threads.
  const std::size_t per = ((n + threads - 1) / threads + 15) / 16 * 16;
  std::vector<std::thread> pool;
  for (unsigned t = 0; t < threads; ++t) {
    const std::size_t begin = std::min(n, t * per);
    const std::size_t end = std::min(n, begin + per);
    pool.emplace_back([=] {
      for (int r = 0; r < passes; ++r) streamScale(p + begin, end - begin, k);
    });
  }
  for (auto& th : pool) th.join();
}

}  // namespace bench::peers
