// The CPU fast path of interpolation along a trajectory (cpufast/trajectory.hpp).
#include "cpufast/trajectory.hpp"

#include <algorithm>

#include "cpufast/cpufast.hpp"
#include "vkrot/reference_trajectory.hpp"

namespace vkrot::cpufast {

void keyframeSlerp(ThreadPool& pool, const float* table, std::uint32_t keyCount, const float* t,
                   glm::quat* out, std::size_t n) {
  const float* segments = table + ref::KeyframeTable::timesFloats(keyCount);
  const float lo = table[2 * keyCount], hi = table[2 * keyCount + 1];
  forRange(pool, n, [&](std::size_t begin, std::size_t end) {
    constexpr std::size_t kBlock = 256;
    alignas(64) glm::quat a[kBlock], b[kBlock];
    alignas(64) float u[kBlock];
    for (std::size_t first = begin; first < end; first += kBlock) {
      const std::size_t count = std::min(kBlock, end - first);
      for (std::size_t j = 0; j < count; ++j) {
        const float tj = std::min(std::max(t[first + j], lo), hi);
        const float* s = segments + ref::KeyframeTable::kSegmentFloats * ref::keyframeSegment(table, keyCount, tj);
        a[j] = ref::quatFromXyzw(s[0], s[1], s[2], s[3]);
        b[j] = ref::quatFromXyzw(s[4], s[5], s[6], s[7]);
        u[j] = (tj - s[8]) * s[9] + s[10];
      }
      slerpEach(pool, a, b, u, out + first, count, ref::SlerpPath::Direct);
    }
  });
}

}  // namespace vkrot::cpufast
