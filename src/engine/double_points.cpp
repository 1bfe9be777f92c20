#include "vkrot/double_points.hpp"

#include <algorithm>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <glm/common.hpp>

#include "vkrot/error.hpp"
#include "vkrot/reference.hpp"
#include "vkrot/reference_spline.hpp"
#include "vkrot/reference_trajectory.hpp"

namespace vkrot {
namespace {

// The largest half-extent of a run: its residuals stay far inside float range.
constexpr double kMaxRunHalfExtent = 0x1p100;

struct Run {
  std::size_t begin = 0;
  std::size_t end = 0;
  glm::dvec3 offset{0.0};
};

// A run from `begin`: grows while the bounding box's half-diagonal stays within half the
// smallest |p| of the run (and below kMaxRunHalfExtent); the offset is the box's centre.
Run runFrom(std::span<const glm::dvec3> p, std::size_t begin) {
  const std::size_t limit = std::min(p.size(), begin + kDoubleRunPoints);
  glm::dvec3 lo = p[begin], hi = lo;
  double minNorm = ref::safeLength(lo);
  std::size_t end = begin + 1;
  for (; end < limit; ++end) {
    const glm::dvec3 lo2 = glm::min(lo, p[end]), hi2 = glm::max(hi, p[end]);
    const double m = std::min(minNorm, ref::safeLength(p[end]));
    const double h = 0.5 * ref::safeLength(hi2 - lo2);
    if (!(h <= 0.5 * m) || h > kMaxRunHalfExtent) break;
    lo = lo2;
    hi = hi2;
    minNorm = m;
  }
  return {begin, end, 0.5 * (lo + hi)};
}

void checkSpans(std::span<const glm::dvec3> in, std::span<glm::dvec3> out, const char* what) {
  if (in.size() != out.size()) {
    throw Error(Error::Kind::InvalidArgument,
                std::string(what) + ": input has " + std::to_string(in.size()) +
                    " points, output " + std::to_string(out.size()));
  }
  const auto a = reinterpret_cast<std::uintptr_t>(in.data());
  const auto b = reinterpret_cast<std::uintptr_t>(out.data());
  const std::uintptr_t bytes = in.size() * sizeof(glm::dvec3);
  if (a != b && a < b + bytes && b < a + bytes) {
    throw Error(Error::Kind::InvalidArgument,
                std::string(what) + ": input and output overlap partially (they may be the "
                                    "same array, or disjoint)");
  }
}

// Cuts `in` into runs, hands the float residuals to `device`, then writes
// out[i] = host(run, i) + r[i] in double.
void runOnResiduals(std::span<const glm::dvec3> in, std::span<glm::dvec3> out,
                    const std::function<void(std::vector<glm::vec3>&)>& device,
                    const std::function<void(const Run&, std::size_t, std::vector<glm::vec3>&,
                                             std::span<glm::dvec3>)>& host) {
  std::vector<Run> runs;
  for (std::size_t begin = 0; begin < in.size(); begin = runs.back().end) {
    runs.push_back(runFrom(in, begin));
  }
  std::vector<glm::vec3> r(in.size());
  for (const Run& run : runs) {
    for (std::size_t i = run.begin; i < run.end; ++i) r[i] = glm::vec3(in[i] - run.offset);
  }
  device(r);
  for (std::size_t k = 0; k < runs.size(); ++k) host(runs[k], k, r, out);
}

}  // namespace

void transformDoublePoints(Engine& engine, const Pose& pose, std::span<const glm::dvec3> in,
                           std::span<glm::dvec3> out) {
  checkSpans(in, out, "transformDoublePoints");
  // Pose checks (zero or non-finite rotation, non-finite translation) before any work.
  const Pose local = pose.offsetFor(glm::dvec3(0.0)).local;
  runOnResiduals(
      in, out, [&](std::vector<glm::vec3>& r) { engine.transform(local, r); },
      [&](const Run& run, std::size_t, std::vector<glm::vec3>& r, std::span<glm::dvec3> o) {
        const glm::dvec3 moved = pose.apply(run.offset);
        for (std::size_t i = run.begin; i < run.end; ++i) o[i] = moved + glm::dvec3(r[i]);
      });
}

void rotateDoublePoints(Engine& engine, std::span<const glm::quat> q,
                        std::span<const glm::dvec3> in, std::span<glm::dvec3> out) {
  checkSpans(in, out, "rotateDoublePoints");
  if (q.size() != in.size()) {
    throw Error(Error::Kind::InvalidArgument,
                "rotateDoublePoints: " + std::to_string(q.size()) + " quaternions for " +
                    std::to_string(in.size()) + " points");
  }
  runOnResiduals(
      in, out, [&](std::vector<glm::vec3>& r) { engine.rotate(q, r); },
      [&](const Run& run, std::size_t, std::vector<glm::vec3>& r, std::span<glm::dvec3> o) {
        for (std::size_t i = run.begin; i < run.end; ++i) {
          const glm::dquat unit = ref::normalize(glm::dquat(q[i]));
          o[i] = ref::rotate(unit, run.offset) + glm::dvec3(r[i]);
        }
      });
}

void transformInterpolatedDoublePoints(Engine& engine, const Pose& start, const Pose& end,
                                       std::span<const float> tau,
                                       std::span<const glm::dvec3> in, std::span<glm::dvec3> out) {
  checkSpans(in, out, "transformInterpolatedDoublePoints");
  if (tau.size() != in.size()) {
    throw Error(Error::Kind::InvalidArgument,
                "transformInterpolatedDoublePoints: " + std::to_string(tau.size()) +
                    " times for " + std::to_string(in.size()) + " points");
  }
  const PoseArc arc(start, end);
  runOnResiduals(
      in, out,
      [&](std::vector<glm::vec3>& r) {
        engine.transformInterpolated(start, end, tau, r, /*rotateOnly=*/true);
      },
      [&](const Run& run, std::size_t, std::vector<glm::vec3>& r, std::span<glm::dvec3> o) {
        const PoseArc::Point off = arc.point(run.offset);
        for (std::size_t i = run.begin; i < run.end; ++i) {
          o[i] = arc.at(off, static_cast<double>(tau[i])) + glm::dvec3(r[i]);
        }
      });
}

void transformInterpolatedDoublePoints(Engine& engine, std::span<const double> keyTimes,
                                       std::span<const Pose> keyPoses, std::span<const float> times,
                                       std::span<const glm::dvec3> in, std::span<glm::dvec3> out,
                                       const KeyframeOptions& options) {
  checkSpans(in, out, "transformInterpolatedDoublePoints");
  if (times.size() != in.size()) {
    throw Error(Error::Kind::InvalidArgument,
                "transformInterpolatedDoublePoints: " + std::to_string(times.size()) +
                    " times for " + std::to_string(in.size()) + " points");
  }
  std::optional<ref::PoseTrack> track;  // made once the engine has checked the keyframes
  std::optional<ref::RotationSplineSolution> spline;
  const bool withSpline = options.rotation == KeyframeRotation::Spline;
  // The spline solved once, for the device call (solvedSpline) and the host part. Only when the
  // counts allow a solve; the engine's checks of the keyframes come first either way, so a bad
  // call gets their message.
  KeyframeOptions deviceOptions = options;
  if (withSpline && keyTimes.size() == keyPoses.size() && keyTimes.size() >= 2) {
    std::vector<glm::dquat> rotations;
    for (const Pose& p : keyPoses) rotations.push_back(p.rotation);
    spline.emplace(ref::solveRotationSpline(keyTimes, rotations));
    deviceOptions.solvedSpline = &*spline;
  }
  runOnResiduals(
      in, out,
      [&](std::vector<glm::vec3>& r) {
        engine.transformInterpolated(keyTimes, keyPoses, times, r, deviceOptions, /*rotateOnly=*/true);
        track.emplace(keyTimes, keyPoses);
      },
      [&](const Run& run, std::size_t, std::vector<glm::vec3>& r, std::span<glm::dvec3> o) {
        if (withSpline) {
          // R(t) o + T(t): the spline's rotation in double, the translation linear on the segment.
          for (std::size_t i = run.begin; i < run.end; ++i) {
            const double t = options.timeOrigin + double(times[i]);
            const ref::PoseTrack::Where w = track->locate(t);
            const glm::dvec3& t0 = keyPoses[w.segment].translation;
            const glm::dvec3& t1 = keyPoses[w.segment + 1].translation;
            const glm::dquat q = ref::rotationSplineAt(keyTimes, *spline, t);
            o[i] = ref::rotate(q, run.offset) + (t0 + w.u * (t1 - t0)) + glm::dvec3(r[i]);
          }
          return;
        }
        std::uint32_t segment = UINT32_MAX;
        PoseArc::Point off;
        for (std::size_t i = run.begin; i < run.end; ++i) {
          const ref::PoseTrack::Where w = track->locate(options.timeOrigin + double(times[i]));
          if (w.segment != segment) {
            segment = w.segment;
            off = track->arc(segment).point(run.offset);
          }
          o[i] = track->arc(segment).at(off, w.u) + glm::dvec3(r[i]);
        }
      });
}

}  // namespace vkrot
