// The scalar reference of interpolation along a trajectory (vkrot/reference_trajectory.hpp).
#include "vkrot/reference_trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace vkrot::ref {

KeyframeTable makeKeyframeTable(std::span<const double> times, std::span<const glm::dquat> rotations,
                                double origin) {
  KeyframeTable table;
  const auto keys = static_cast<std::uint32_t>(times.size());
  table.keyCount = keys;
  const std::size_t head = KeyframeTable::timesFloats(keys);
  table.data.assign(head + KeyframeTable::kSegmentFloats * (keys - 1), 0.0f);
  for (std::size_t i = 0; i < head; ++i) {
    table.data[i] = i < keys ? static_cast<float>(times[i] - origin) : std::numeric_limits<float>::infinity();
  }
  for (std::uint32_t i = 0; i + 1 < keys; ++i) {
    const SlerpArc<double> arc = slerpArc(rotations[i], rotations[i + 1], SlerpPath::Shortest);
    float* s = table.data.data() + head + KeyframeTable::kSegmentFloats * i;
    const double q[8] = {arc.a.x, arc.a.y, arc.a.z, arc.a.w, arc.b.x, arc.b.y, arc.b.z, arc.b.w};
    for (int k = 0; k < 8; ++k) s[k] = static_cast<float>(q[k]);
    const double t0 = times[i] - origin, t1 = times[i + 1] - origin;
    const double invDt = 1.0 / (t1 - t0);
    s[8] = table.data[i];
    s[9] = static_cast<float>(invDt);
    s[10] = static_cast<float>((double(s[8]) - t0) * invDt);
    s[11] = static_cast<float>(arc.omega);
    s[12] = static_cast<float>(arc.sincOmega);
  }
  return table;
}

std::uint32_t keyframeSegment(const float* times, std::uint32_t keyCount, float t) {
  std::uint32_t lo = 0, hi = keyCount - 1;
  while (hi - lo > 1) {
    const std::uint32_t mid = (lo + hi) >> 1;
    if (times[mid] < t) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return lo;
}

glm::quat keyframeSlerp(const float* table, std::uint32_t keyCount, float t) {
  if (std::isnan(t)) return quatFromXyzw(t, t, t, t);
  t = std::clamp(t, table[0], table[keyCount - 1]);
  const std::uint32_t i = keyframeSegment(table, keyCount, t);
  const float* s = table + KeyframeTable::timesFloats(keyCount) + KeyframeTable::kSegmentFloats * i;
  const SlerpArc<float> arc{quatFromXyzw(s[0], s[1], s[2], s[3]), quatFromXyzw(s[4], s[5], s[6], s[7]), s[11],
                            s[12]};
  const float u = (t - s[8]) * s[9] + s[10];
  return slerpOnArc(arc, u);
}

}  // namespace vkrot::ref
