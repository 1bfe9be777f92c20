// The CPU fast path of squad (cpufast/spline.hpp; the rotation spline is spline_simd.cpp).
#include "cpufast/spline.hpp"

#include <algorithm>

#include "cpufast/cpufast.hpp"
#include "vkrot/reference_spline.hpp"

namespace vkrot::cpufast {

void squadKeyframes(ThreadPool& pool, const float* table, std::uint32_t keyCount, const float* t, glm::quat* out,
                    std::size_t n) {
  const float* segments = table + ref::KeyframeTable::timesFloats(keyCount);
  const float lo = table[2 * keyCount], hi = table[2 * keyCount + 1];
  forRange(pool, n, [&](std::size_t begin, std::size_t end) {
    constexpr std::size_t kBlock = 256;
    alignas(64) glm::quat qa[kBlock], qb[kBlock], sa[kBlock], sb[kBlock];
    alignas(64) float u[kBlock], h[kBlock];
    for (std::size_t first = begin; first < end; first += kBlock) {
      const std::size_t count = std::min(kBlock, end - first);
      for (std::size_t j = 0; j < count; ++j) {
        const float tj = std::min(std::max(t[first + j], lo), hi);
        const float* s = segments + ref::KeyframeTable::kPoseSegmentFloats * ref::splineSegment(table, keyCount, tj);
        qa[j] = ref::quatFromXyzw(s[0], s[1], s[2], s[3]);
        qb[j] = ref::quatFromXyzw(s[4], s[5], s[6], s[7]);
        sa[j] = ref::quatFromXyzw(s[8], s[9], s[10], s[11]);
        sb[j] = ref::quatFromXyzw(s[12], s[13], s[14], s[15]);
        u[j] = (tj - s[16]) * s[17] + s[18];
        h[j] = 2.0f * u[j] * (1.0f - u[j]);
      }
      slerpEach(pool, qa, qb, u, qa, count, ref::SlerpPath::Direct);
      slerpEach(pool, sa, sb, u, sa, count, ref::SlerpPath::Direct);
      slerpEach(pool, qa, sa, h, out + first, count, ref::SlerpPath::Direct);
    }
  });
}

}  // namespace vkrot::cpufast
