// The point-cloud job's de-skew along a trajectory (TrajectorySpec): the point times on the
// trajectory's clock, and ChunkTransform::alongTrajectory (chunk_transform.hpp).
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <span>

#include "pointcloud/chunk_transform.hpp"
#include "vkrot/error.hpp"

namespace vkrot::pointcloud::detail {

TrajectoryClock::TrajectoryClock(const TrajectorySpec& s) : spec(s) {
  keyTimes.reserve(s.times.size());
  for (const double t : s.times) keyTimes.push_back(t - s.times.front());
  // Both near 1.7e9 for absolute times: the difference is exact (Sterbenz).
  shift = s.timeBase - s.times.front();
}

namespace {

// A time as plain decimals where that reads well (1700000000.15, 150000000), else shortText.
std::string timeText(double v) {
  if (v != 0 && !(std::fabs(v) >= 1e-6 && std::fabs(v) < 1e17)) return shortText(v);
  char text[64];
  return std::string(text, std::to_chars(text, text + sizeof text, v, std::chars_format::fixed).ptr);
}

}  // namespace

void TrajectoryClock::pointTimes(const std::string& inputName, const io::Chunk& chunk,
                                 std::vector<double>& values, std::vector<double>& rel) const {
  chunk.scalar(spec.timeProperty, values);
  rel.resize(values.size());
  const double first = keyTimes.front(), last = keyTimes.back();
  bool ok = true;
  for (std::size_t i = 0; i < values.size(); ++i) {
    rel[i] = shift + values[i] * spec.timeUnit;
    ok &= (rel[i] >= first) & (rel[i] <= last);  // false for NaN
  }
  if (ok) return;
  const double u = spec.timeUnit;
  const std::string unit = u == 1.0    ? "s"
                           : u == 1e-3 ? "ms"
                           : u == 1e-6 ? "us"
                           : u == 1e-9 ? "ns"
                                       : "units of " + shortText(u) + " s";
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (rel[i] >= first && rel[i] <= last) continue;
    const std::string what = "time '" + spec.timeProperty + "'";
    const std::string head = inputName + ": " + chunk.where(i) + ": ";
    if (!std::isfinite(values[i])) throw Error(Error::Kind::Input, head + what + " is not finite");
    const double seconds = spec.timeBase + values[i] * spec.timeUnit;
    const double off = rel[i] < first ? first - rel[i] : rel[i] - last;
    char offText[32];
    std::snprintf(offText, sizeof offText, "%.3g", off);
    throw Error(Error::Kind::Input,
                head + what + " = " + timeText(values[i]) + " " + unit + ", i.e. " +
                    timeText(seconds) + " s, is outside the trajectory " + spec.name +
                    " [" + timeText(spec.times.front()) + ", " + timeText(spec.times.back()) +
                    "] s (" + offText + " s " +
                    (rel[i] < first ? "before its first pose" : "after its last pose") +
                    "); a point's time is --time-base + value x --time-unit, here " +
                    timeText(spec.timeBase) + " s + value x " + shortText(u) + " s");
  }
}

void ChunkTransform::alongTrajectory(io::Chunk& chunk, bool& finite) {
  // A device call's points span at most this many seconds, so that their float time offsets
  // (from the middle) resolve 3e-8 s. A chunk whose times span more is sorted by time and cut.
  constexpr double kTimeWindow = 1.0;
  const std::size_t n = chunk.size();
  clock->pointTimes(inputName, chunk, times, relTimes);
  const auto [loIt, hiIt] = std::minmax_element(relTimes.begin(), relTimes.end());
  const double lo = *loIt, hi = *hiIt;
  const double t0 = trajectory->times.front();
  if (!stats.timeRange) stats.timeRange = std::array<double, 2>{t0 + lo, t0 + hi};
  (*stats.timeRange)[0] = std::min((*stats.timeRange)[0], t0 + lo);
  (*stats.timeRange)[1] = std::max((*stats.timeRange)[1], t0 + hi);
  order.resize(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = static_cast<std::uint32_t>(i);
  const bool windows = hi - lo > kTimeWindow;
  if (windows) {
    std::stable_sort(order.begin(), order.end(),
                     [&](std::uint32_t a, std::uint32_t b) { return relTimes[a] < relTimes[b]; });
  }
  const std::vector<double>& keys = clock->keyTimes;
  if (cpu) reference.resize(n);
  const bool withNormals = chunk.hasNormals();
  for (std::size_t begin = 0; begin < n;) {
    std::size_t end = n;
    double wlo = lo, whi = hi;
    if (windows) {
      wlo = relTimes[order[begin]];
      end = begin + 1;
      while (end < n && relTimes[order[end]] - wlo <= kTimeWindow) ++end;
      whi = relTimes[order[end - 1]];
    }
    // The poses around the window's times; all of them for the spline, which depends on every
    // pose: solved once per job (`spline`), handed to every call so that none solves it again.
    const bool withSpline = spline.has_value();
    const std::uint32_t first = withSpline ? 0 : track->locate(wlo).segment;
    const std::uint32_t last =
        withSpline ? static_cast<std::uint32_t>(keys.size() - 1) : track->locate(whi).segment + 1;
    const std::span<const double> keySlice(keys.data() + first, last - first + 1);
    const std::span<const Pose> poseSlice(trajectory->poses.data() + first, last - first + 1);
    // Offsets within +-(whi - wlo) / 2: a 0.1 s sweep resolves 2e-9 s.
    const double origin = 0.5 * (wlo + whi);
    const KeyframeOptions options{OutOfRange::Clamp, origin,
                                  withSpline ? KeyframeRotation::Spline : KeyframeRotation::Slerp,
                                  withSpline ? &*spline : nullptr};
    const std::size_t m = end - begin;
    windowPoints.resize(m);
    windowTimes.resize(m);
    for (std::size_t k = 0; k < m; ++k) {
      const std::uint32_t i = order[begin + k];
      windowPoints[k] = r[i];
      windowTimes[k] = static_cast<float>(relTimes[i] - origin);
    }
    if (cpu) windowReference = windowPoints;
    engine.transformInterpolated(keySlice, poseSlice, windowTimes, windowPoints, options, true);
    if (cpu) cpu->transformInterpolated(keySlice, poseSlice, windowTimes, windowReference, options, true);
    for (std::size_t k = 0; k < m; ++k) {
      const std::uint32_t i = order[begin + k];
      r[i] = windowPoints[k];
      if (cpu) reference[i] = windowReference[k];
    }
    if (withNormals) {
      for (std::size_t k = 0; k < m; ++k) windowPoints[k] = normals[order[begin + k]];
      engine.transformInterpolated(keySlice, poseSlice, windowTimes, windowPoints, options, true);
      for (std::size_t k = 0; k < m; ++k) normals[order[begin + k]] = windowPoints[k];
    }
    begin = end;
  }
  if (cpu) {
    const auto checkStart = Clock::now();
    compareWithReference(chunk, spline ? kTrajectorySplineCheckBoundEps : kTrajectoryCheckBoundEps);
    stats.checkSeconds += secondsSince(checkStart);
  }
  // The offsets' part at the exact (double) time: the device's float time offset, within
  // 3e-8 s, then moves only r (by |omega| |r| 3e-8), not the far-away R(t) o + T(t).
  if (spline) {
    // The spline's rotation in double, the translation linear on the segment.
    const std::vector<Pose>& poses = trajectory->poses;
    for (const Run& run : runs) {
      for (std::size_t i = run.begin; i < run.end; ++i) {
        const ref::PoseTrack::Where w = track->locate(relTimes[i]);
        const glm::dvec3& t0 = poses[w.segment].translation;
        const glm::dvec3& t1 = poses[w.segment + 1].translation;
        const glm::dquat q = ref::rotationSplineAt(keys, *spline, relTimes[i]);
        chunk.positions[i] = ref::rotate(q, run.offset) + (t0 + w.u * (t1 - t0)) + glm::dvec3(r[i]);
        finite &= fits(r[i], chunk.positions[i]);
      }
    }
    return;
  }
  for (const Run& run : runs) {
    std::uint32_t segment = UINT32_MAX;
    PoseArc::Point off;
    for (std::size_t i = run.begin; i < run.end; ++i) {
      const ref::PoseTrack::Where w = track->locate(relTimes[i]);
      if (w.segment != segment) {
        segment = w.segment;
        off = track->arc(segment).point(run.offset);
      }
      chunk.positions[i] = track->arc(segment).at(off, w.u) + glm::dvec3(r[i]);
      finite &= fits(r[i], chunk.positions[i]);
    }
  }
}

}  // namespace vkrot::pointcloud::detail
