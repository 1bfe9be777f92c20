// The scalar reference of interpolation along a trajectory (vkrot/reference_trajectory.hpp).
#include "vkrot/reference_trajectory.hpp"

#include "pose_table.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace vkrot::ref {

KeyframeTable makeKeyframeTable(std::span<const double> times, std::span<const glm::dquat> rotations,
                                double origin, bool clamp) {
  KeyframeTable table;
  const auto keys = static_cast<std::uint32_t>(times.size());
  table.keyCount = keys;
  const std::size_t head = KeyframeTable::timesFloats(keys);
  table.data.assign(head + KeyframeTable::kSegmentFloats * (keys - 1), 0.0f);
  for (std::uint32_t i = 0; i < keys; ++i) {
    const double t = times[i] - origin;
    table.data[i] = static_cast<float>(t);
    table.data[keys + i] = static_cast<float>(t - double(table.data[i]));
  }
  const float inf = std::numeric_limits<float>::infinity();
  table.data[2 * keys] = clamp ? table.data[0] : -inf;
  table.data[2 * keys + 1] = clamp ? table.data[keys - 1] : inf;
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

KeyframeTable detail::withTranslations(const KeyframeTable& rotations, std::span<const glm::dvec3> translations) {
  KeyframeTable table;
  table.keyCount = rotations.keyCount;
  table.segmentFloats = KeyframeTable::kPoseSegmentFloats;
  const std::size_t head = KeyframeTable::timesFloats(table.keyCount);
  table.data.assign(head + KeyframeTable::kPoseSegmentFloats * (table.keyCount - 1), 0.0f);
  std::copy(rotations.data.begin(), rotations.data.begin() + static_cast<std::ptrdiff_t>(head), table.data.begin());
  for (std::uint32_t i = 0; i + 1 < table.keyCount; ++i) {
    const float* from = rotations.data.data() + head + KeyframeTable::kSegmentFloats * i;
    float* s = table.data.data() + head + KeyframeTable::kPoseSegmentFloats * i;
    std::copy(from, from + KeyframeTable::kSegmentFloats, s);
    const glm::dvec3 d = translations[i + 1] - translations[i];
    for (int k = 0; k < 3; ++k) {
      s[16 + k] = static_cast<float>(translations[i][k]);
      s[20 + k] = static_cast<float>(d[k]);
    }
  }
  return table;
}

KeyframeTable makePoseTable(std::span<const double> times, std::span<const glm::dquat> rotations,
                            std::span<const glm::dvec3> translations, double origin, bool clamp) {
  return detail::withTranslations(makeKeyframeTable(times, rotations, origin, clamp), translations);
}

std::uint32_t keyframeSegment(const float* times, std::uint32_t keyCount, float t) {
  std::uint32_t lo = 0, hi = keyCount - 1;
  while (hi - lo > 1) {
    const std::uint32_t mid = (lo + hi) >> 1;
    if (times[mid] < t || (times[mid] == t && times[keyCount + mid] < 0.0f)) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return lo;
}

glm::quat keyframeSlerp(const float* table, std::uint32_t keyCount, float t) {
  if (std::isnan(t)) return quatFromXyzw(t, t, t, t);
  t = std::min(std::max(t, table[2 * keyCount]), table[2 * keyCount + 1]);
  const std::uint32_t i = keyframeSegment(table, keyCount, t);
  const float* s = table + KeyframeTable::timesFloats(keyCount) + KeyframeTable::kSegmentFloats * i;
  const SlerpArc<float> arc{quatFromXyzw(s[0], s[1], s[2], s[3]), quatFromXyzw(s[4], s[5], s[6], s[7]), s[11],
                            s[12]};
  const float u = (t - s[8]) * s[9] + s[10];
  return slerpOnArc(arc, u);
}

glm::vec3 deskewKeyframes(const float* table, std::uint32_t keyCount, float t, const glm::vec3& p, bool rotateOnly) {
  if (std::isnan(t)) return glm::vec3(t);
  t = std::min(std::max(t, table[2 * keyCount]), table[2 * keyCount + 1]);
  const std::uint32_t i = keyframeSegment(table, keyCount, t);
  const float* s = table + KeyframeTable::timesFloats(keyCount) + KeyframeTable::kPoseSegmentFloats * i;
  const SlerpArc<float> arc{quatFromXyzw(s[0], s[1], s[2], s[3]), quatFromXyzw(s[4], s[5], s[6], s[7]), s[11],
                            s[12]};
  const float u = (t - s[8]) * s[9] + s[10];
  const glm::vec3 r = rotateUnit(slerpOnArc(arc, u), p);
  if (rotateOnly) return r;
  const glm::vec3 tr(s[16] + u * s[20], s[17] + u * s[21], s[18] + u * s[22]);
  return glm::vec3(r.x + tr.x, r.y + tr.y, r.z + tr.z);
}

PoseTrack::PoseTrack(std::span<const double> times, std::span<const Pose> poses)
    : times_(times.begin(), times.end()) {
  arcs_.reserve(poses.size() - 1);
  for (std::size_t i = 0; i + 1 < poses.size(); ++i) arcs_.emplace_back(poses[i], poses[i + 1]);
}

PoseTrack::Where PoseTrack::locate(double t) const {
  t = std::min(std::max(t, times_.front()), times_.back());
  const auto first = std::lower_bound(times_.begin(), times_.end(), t);
  const std::ptrdiff_t s = std::clamp<std::ptrdiff_t>((first - times_.begin()) - 1, 0,
                                                      static_cast<std::ptrdiff_t>(arcs_.size()) - 1);
  const auto i = static_cast<std::size_t>(s);
  return {static_cast<std::uint32_t>(i), (t - times_[i]) / (times_[i + 1] - times_[i])};
}

glm::dvec3 PoseTrack::apply(double t, const glm::dvec3& p) const {
  const Where w = locate(t);
  return arcs_[w.segment].at(arcs_[w.segment].point(p), w.u);
}

}  // namespace vkrot::ref
