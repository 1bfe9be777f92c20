// vkrot's scalar reference for smooth interpolation along a trajectory: the cubic rotation spline
// with SciPy RotationSpline's definition and GLM's squad. The host side solves and prepares in
// double (O(K)); the float functions are the formulas of shaders/quat_spline.glsl, one query at a
// time. Conventions as vkrot/reference.hpp and vkrot/reference_trajectory.hpp.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <glm/gtc/quaternion.hpp>

#include "vkrot/export.hpp"
#include "vkrot/reference.hpp"
#include "vkrot/reference_trajectory.hpp"

VKROT_API_BEGIN
namespace vkrot::ref {

// SciPy RotationSpline(times, rotations) solved in double. With q_i the unit keyframes (each
// negated where needed so that dot(q_i, q_(i+1)) >= 0; the same rotations), segment i is
// R(t) = q_i exp(v_i(tau)), tau = t - t_i in [0, dt_i], with the rotation vector v_i a cubic:
//   v_i(tau) = rates_i tau + b_i tau^2 + c_i tau^3,  v_i(0) = 0,  v_i(dt_i) = rotvecs_i,
//   v_i'(0) = rates_i (the angular rate at knot i), v_i'(dt_i) = rotvecDots_i = A(rotvecs_i) rates_(i+1),
// rotvecs_i = log(q_i^-1 q_(i+1)) (angle <= pi), A the angular-rate to rotation-vector-derivative
// matrix. rates_0 = rotvecs_0 / dt_0 and rates_(K-1) = rotvecs_(K-2) / dt_(K-2) (SciPy's end
// conditions); the interior rates make the angular acceleration continuous at every interior
// knot: a block-tridiagonal system (diagonal 4 (1/dt_(i-1) + 1/dt_i) I, off-diagonal blocks
// 2 A^-1(rotvecs_(i-1)) / dt_(i-1) and 2 A(rotvecs_i) / dt_i) whose right-hand side holds the
// non-linear term of the acceleration, solved by block Thomas elimination (the system is block
// diagonally dominant) inside SciPy's fixed-point iteration, here run to convergence (relative
// change < 1e-13, at most 100 sweeps; SciPy stops at 1e-9 or 10 sweeps).
struct RotationSplineSolution {
  std::vector<double> times;          // the K keyframe times it was solved for
  std::vector<glm::dquat> rotations;  // K unit keyframes, hemisphere-chained
  std::vector<glm::dvec3> rotvecs;    // K - 1
  std::vector<glm::dvec3> rates;      // K angular rates at the knots (rad per time unit)
  std::vector<glm::dvec3> rotvecDots; // K - 1
  int iterations = 0;                 // fixed-point sweeps done (0 for K = 2)
  // Whether the sweeps settled. SciPy's iteration diverges for keyframes that turn fast
  // between very uneven gaps (e.g. steps near pi with gaps in a ratio of 100); then the rates
  // are not the spline's (SciPy returns them silently after 10 sweeps; the engine refuses).
  bool converged = true;
};
// `times`: K >= 2, strictly increasing, finite; `rotations`: non-zero, finite (the caller checks).
RotationSplineSolution solveRotationSpline(std::span<const double> times, std::span<const glm::dquat> rotations);

// The spline table of rotation_spline.comp: KeyframeTable's head (times hi/lo, clamp range;
// see reference_trajectory.hpp), then per segment i 16 floats in the fraction u = tau / dt_i:
//   q_i (4), A_i (3), t_start, B_i (3), inv_dt, C_i (3), shift
// with v_i = ((C_i u + B_i) u + A_i) u, A_i = dt rates_i, B_i = 3 rotvecs_i - 2 dt rates_i -
// dt rotvecDots_i, C_i = -2 rotvecs_i + dt rates_i + dt rotvecDots_i (computed in double), and
// t_start, inv_dt, shift as the keyframe table's (u = (t - t_start) inv_dt + shift).
KeyframeTable makeSplineTable(std::span<const double> times, const RotationSplineSolution& solution,
                              double origin, bool clamp);

// The pose table of deskew_keyframes with KeyframeRotation::Spline (iface::kFlagDeskewSpline):
// makeSplineTable's head and 16 floats per segment, each segment followed by T_i (3), 0,
// dT_i = T_(i+1) - T_i (3), 0 (from double, as makePoseTable): 24 floats per segment.
KeyframeTable makeSplinePoseTable(std::span<const double> times, const RotationSplineSolution& solution,
                                  std::span<const glm::dvec3> translations, double origin, bool clamp);

// deskew_keyframes with the spline, one point at time t on a makeSplinePoseTable table: R(t) p
// + (T_s + u dT_s), R(t) the rotation of rotationSpline (the same segment s and fraction u),
// applied by rotateUnit; without the translation when rotateOnly. A NaN t gives NaN.
glm::vec3 deskewSpline(const float* table, std::uint32_t keyCount, float t, const glm::vec3& p, bool rotateOnly);

// The spline's rotation at time t in double (t clamped to [times[0], times[K-1]]; the segment
// as splineSegment on the double times): q_s exp(v_s(t - t_s)), unit. For the host part of a
// de-skew far from the origin (transformInterpolatedDoublePoints, the point-cloud job).
glm::dquat rotationSplineAt(std::span<const double> times, const RotationSplineSolution& solution, double t);

// The segment of a query time for the spline and squad (SciPy RotationSpline's choice:
// searchsorted(times, t, 'right') - 1, clipped to [0, K - 2]): the largest i in [0, K - 2] with
// t_i <= t exactly, or 0; `times` is the table. At an interior key time t_i this is segment i,
// whose u = 0 gives q_i exactly.
std::uint32_t splineSegment(const float* times, std::uint32_t keyCount, float t);

// One query of the spline (rotation_spline.comp): rotation q_s exp(v) (unit), angular velocity
// omega (in the rotating frame, as SciPy's spline(t, 1): dR/dt = R [omega]x, i.e.
// dq/dt = q (omega, 0) / 2) and angular acceleration d omega / dt (spline(t, 2)).
struct SplineSample {
  glm::quat rotation;
  glm::vec3 angularVelocity;
  glm::vec3 angularAcceleration;
};
// t clamped to the clamp range first (Clamp: every output at the clamped time); a NaN t gives NaN.
SplineSample rotationSpline(const float* table, std::uint32_t keyCount, float t);

// Float helpers of quat_spline.glsl, exposed for tests. The rotation vector's exponential
// (unit quaternion of rotation v); SciPy's (I - k1 [v]x + k2 [v]x^2) v' (angular rate from the
// rotation vector's derivative) and its acceleration (the same matrix on v'' plus SciPy's
// non-linear term in v, v').
glm::quat splineExp(const glm::vec3& v);
glm::vec3 splineAngularRate(const glm::vec3& v, const glm::vec3& vd);
glm::vec3 splineAngularAcceleration(const glm::vec3& v, const glm::vec3& vd, const glm::vec3& vdd);

// GLM's squad along K keyframes (glm/gtx/quaternion.hpp): on segment i, with u the fraction,
//   squad = mix(mix(q_i, q_(i+1), u), mix(s_i, s_(i+1), u), 2 u (1 - u))
// where mix is glm::mix (slerp on the direct arc, no flip), q_i the unit keyframes
// hemisphere-chained as for the spline, and s_i = glm::intermediate(q_(i-1), q_i, q_(i+1)) =
// exp(-(log(q_(i+1) q_i^-1) + log(q_(i-1) q_i^-1)) / 4) q_i, computed in double; s_0 = q_0 and
// s_(K-1) = q_(K-1) (the ends have no neighbour). The table: KeyframeTable's head, then per
// segment 24 floats: q_i (4), q_(i+1) (4), s_i (4), s_(i+1) (4), t_start, inv_dt, shift,
// Omega_q, sinc Omega_q, Omega_s, sinc Omega_s, 0 (the two fixed arcs of slerpArc, Direct).
KeyframeTable makeSquadTable(std::span<const double> times, std::span<const glm::dquat> rotations,
                             double origin, bool clamp);
// The intermediate control quaternions s_0 .. s_(K-1) (double) of the chained unit keyframes.
std::vector<glm::dquat> squadControls(std::span<const glm::dquat> chained);
// The unit keyframes, each negated where needed so that dot(q_i, q_(i+1)) >= 0.
std::vector<glm::dquat> chainHemispheres(std::span<const glm::dquat> rotations);
// One squad query (squad_keyframes.comp): the segment as splineSegment, the two fixed-arc slerps,
// then the direct slerp between them at h = 2 u (1 - u). A NaN t gives NaN.
glm::quat squadKeyframes(const float* table, std::uint32_t keyCount, float t);

}  // namespace vkrot::ref

VKROT_API_END
