// vkrot's scalar reference for interpolation along a trajectory: the keyframe table the
// kernels read (prepared in double) and the float formulas of shaders/quat_trajectory.glsl.
// Conventions as vkrot/reference.hpp.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <glm/gtc/quaternion.hpp>

#include "vkrot/export.hpp"
#include "vkrot/pose.hpp"
#include "vkrot/reference.hpp"

VKROT_API_BEGIN
namespace vkrot::ref {

// The keyframe table of keyframe_slerp, as floats: first the K keyframe times relative to the
// time origin as float pairs hi_i (rounded to float) then lo_i (t_i - hi_i, rounded), so that a
// float query compares with the exact double time; then the clamp range [c0, c1] (the float
// end times for clamping, else -Inf, +Inf: the engine checked the queries), padded with zeros to
// a multiple of 4; then per segment i
// (K - 1 of them) 16 floats: the unit rotation a = q_i (4), b = q_(i+1) negated when
// dot(q_i, q_(i+1)) < 0 (the shortest path, as SciPy's rotation-vector delta) (4), t_start (the
// float time of key i), inv_dt = 1 / (t_(i+1) - t_i), shift = (t_start - t_i) inv_dt, Omega,
// sinc(Omega) (Omega and the normalisations in double, like ref::slerpArc<double>), 3 zeros.
// makePoseTable's segments have 24 floats: these 16, then T_i (3), 0, dT_i = T_(i+1) - T_i (3), 0.
struct KeyframeTable {
  std::uint32_t keyCount = 0;
  std::uint32_t segmentFloats = 16;  // kSegmentFloats, or kPoseSegmentFloats
  std::vector<float> data;
  // Floats before the first segment.
  static std::size_t timesFloats(std::uint32_t keys) { return (2 * std::size_t(keys) + 2 + 3) & ~std::size_t(3); }
  static constexpr std::size_t kSegmentFloats = 16;
  static constexpr std::size_t kPoseSegmentFloats = 24;
};

// Builds the table from K >= 2 keyframe times (strictly increasing, finite; the caller checks)
// and rotations (non-zero, finite; normalised here), times taken relative to `origin`; `clamp`
// sets the clamp range.
KeyframeTable makeKeyframeTable(std::span<const double> times, std::span<const glm::dquat> rotations,
                                double origin, bool clamp);

// The pose table of deskew_keyframes: as makeKeyframeTable, with each segment's translation
// T_i and dT_i = T_(i+1) - T_i computed in double and rounded to float.
KeyframeTable makePoseTable(std::span<const double> times, std::span<const glm::dquat> rotations,
                            std::span<const glm::dvec3> translations, double origin, bool clamp);

// The segment of query time t (quat_keyframe_segment): the largest i in [0, K - 2] with
// t_i < t exactly (hi_i < t, or hi_i == t and lo_i < 0), or 0; `times` is the table.
std::uint32_t keyframeSegment(const float* times, std::uint32_t keyCount, float t);

// keyframe_slerp for one query time (float, relative to the origin): t clamped to the key
// range, its segment, u = (t - t_start) inv_dt + shift, slerpOnArc. `table` is
// KeyframeTable::data. A NaN t gives NaN.
glm::quat keyframeSlerp(const float* table, std::uint32_t keyCount, float t);

// deskew_keyframes for one point at time t on a pose table: R(t) p + (T_s + u dT_s), R(t) as
// keyframeSlerp and applied by rotateUnit; without the translation when rotateOnly.
glm::vec3 deskewKeyframes(const float* table, std::uint32_t keyCount, float t, const glm::vec3& p, bool rotateOnly);

// The pose along K >= 2 keyframe poses in double, for the part of a de-skew that stays on the
// host: points stored as o + r have the device rotate r by R(t) and the host add R(t) o + T(t)
// (the point-cloud job, transformInterpolatedDoublePoints). At time t the segment is s, the
// largest in [0, K - 2] with t_s < t (else 0: SciPy's searchsorted(times, t) - 1, as the
// kernels choose it), u = (t - t_s) / (t_(s+1) - t_s), and the pose is
// interpolate(pose_s, pose_(s+1), u) (shortest-path slerp, translation linear in u), evaluated
// by the segment's PoseArc: a rotation about its fixed axis, accurate to a few DBL_EPSILON |o|.
// Times outside [t_0, t_(K-1)] are clamped to it.
class PoseTrack {
 public:
  // `times` strictly increasing and finite, poses non-zero and finite (the caller checks).
  PoseTrack(std::span<const double> times, std::span<const Pose> poses);

  // A time's segment and its fraction u in [0, 1] along it.
  struct Where {
    std::uint32_t segment = 0;
    double u = 0;
  };
  Where locate(double t) const;
  // The PoseArc of segment s (poses s and s + 1).
  const PoseArc& arc(std::uint32_t s) const { return arcs_[s]; }
  // R(t) p + T(t) in double.
  glm::dvec3 apply(double t, const glm::dvec3& p) const;

 private:
  std::vector<double> times_;
  std::vector<PoseArc> arcs_;
};

}  // namespace vkrot::ref

VKROT_API_END
