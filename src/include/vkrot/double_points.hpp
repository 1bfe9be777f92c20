// Points stored in double, transformed on the float32 kernels without losing their precision
// far from the origin (map coordinates near 4e6 m, where a float step is 0.25 m).
//
// Method (as the point-cloud job and the service do, job.hpp "Precision"): the points are cut
// into runs of at most kDoubleRunPoints consecutive points, each with an offset o in double, the
// centre of the run's bounding box; a run grows while its half-diagonal stays within half the
// smallest |p| of the run, so every point has |p - o| <= |p| / 2 (an outlier, or a far point
// among near ones, gets a run of its own and is then transformed entirely in double). The
// device works on r = float(p - o) only — a rotation of r — and the host adds the rest in double
// (R o + t, or R_i o, or R(tau) o + t(tau)).
//
// Accuracy, per point, against the same operation evaluated exactly on the double input (eps =
// FLT_EPSILON, quaternions normalised in double):
//   |p' - exact| <= (kRotateEps + 1/2) eps |p - o| + 8 DBL_EPSILON (|o| + |t| + |p'|)
// with |p - o| <= |p| / 2: at most 4.25 eps |p| plus double roundings (vkrot/bounds.hpp).
// De-skew adds the slerp's rotation error, kDeskewRotation |p - o|.
//
// Per-element values are not checked (a NaN or Inf point gives a non-finite result in that
// point only); argument errors are the Engine's (Error(InvalidArgument)), plus mismatched
// lengths and a partial overlap of `in` and `out` (they may be the same array).
#pragma once

#include <cstddef>
#include <span>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

#include "vkrot/engine.hpp"
#include "vkrot/export.hpp"
#include "vkrot/pose.hpp"

VKROT_API_BEGIN
namespace vkrot {

// Most points sharing one offset.
inline constexpr std::size_t kDoubleRunPoints = 256;

// out[i] = pose.apply(in[i]) (R p + t; rotation only for a zero translation).
void transformDoublePoints(Engine& engine, const Pose& pose, std::span<const glm::dvec3> in,
                           std::span<glm::dvec3> out);

// out[i] = R(q[i]) in[i], q[i] a float quaternion (x, y, z, w storage) normalised as
// Engine::rotate does per point (a zero q[i] gives NaN in that point).
void rotateDoublePoints(Engine& engine, std::span<const glm::quat> q,
                        std::span<const glm::dvec3> in, std::span<glm::dvec3> out);

// out[i] = interpolate(start, end, tau[i]).apply(in[i]) (Engine::transformInterpolated's
// de-skew; the device rotates the residuals, PoseArc adds R(tau) o + t(tau) in double).
void transformInterpolatedDoublePoints(Engine& engine, const Pose& start, const Pose& end,
                                       std::span<const float> tau,
                                       std::span<const glm::dvec3> in, std::span<glm::dvec3> out);

// out[i] = the pose at time options.timeOrigin + times[i] along K >= 2 keyframe poses, applied
// to in[i] (Engine::transformInterpolated's keyframe form: slerp of the rotations, translation
// linear in time): the device rotates the residuals by R(t) (rotateOnly), ref::PoseTrack adds
// R(t) o + T(t) in double, so the device's slerp error, kDeskewRotation |p - o| at most twice
// (the keyframe bound, 1.6e-6 rad), applies to |p - o| only. Argument errors and times outside
// the key range as that call (options.outside). With options.rotation =
// KeyframeRotation::Spline the device rotates by the spline's R(t) and the host adds
// ref::rotationSplineAt(t) o + T(t): the spline's error, kDeskewSplineRotation |p - o|, applies
// to |p - o| only.
void transformInterpolatedDoublePoints(Engine& engine, std::span<const double> keyTimes,
                                       std::span<const Pose> keyPoses, std::span<const float> times,
                                       std::span<const glm::dvec3> in, std::span<glm::dvec3> out,
                                       const KeyframeOptions& options = {});

}  // namespace vkrot

VKROT_API_END
