// quat_trajectory.glsl — interpolation along a trajectory of keyframe rotations (GLSL 4.50).
// Conventions as quat_algebra.glsl (quat_slerp.glsl is included): quaternions (x, y, z, w), Hamilton product, unit
// keyframes. Times are floats relative to the host's time origin; each segment's constants are
// prepared in double on the host (ref::makeKeyframeTable) and rounded to float once.
//
// Accuracy (float32, against the long-double oracle on the double keyframes and the float query):
//   * quat_keyframe_slerp: angle error <= 8e-7 rad on the unit 3-sphere (half the 3-D rotation
//     angle; DESIGN.md's metric) and | |q| - 1 | <= 4 FLT_EPSILON: the slerp bound 4e-7 rad of
//     quat_slerp_arc plus Omega |du| <= (pi/2) (1.5 FLT_EPSILON) for the segment fraction u.
//
// No function here reads buffers; the keyframe search reads times through keyframe_time(i) and
// keyframe_time_lo(i) (the time as a float pair hi + lo of the double time), which the including
// shader defines before including this file.

#ifndef VKROT_QUAT_TRAJECTORY_GLSL
#define VKROT_QUAT_TRAJECTORY_GLSL

#include "quat_slerp.glsl"

// Whether keyframe time hi + lo (a float pair of the double time) is before the float t, exactly.
// Bound: exact. Builtins: none.
bool quat_keyframe_before(float hi, float lo, float t) { return hi < t || (hi == t && lo < 0.0); }

// The segment of a query time t among K >= 2 strictly increasing keyframe times (SciPy Slerp's
// choice: searchsorted(times, t, 'left') - 1, clipped to [0, K - 2]): the largest i in
// [0, K - 2] whose exact time is before t, or 0. A binary search: ceil(log2(K - 1)) steps.
// Bound: exact (the segment of the exact times). Builtins: none.
uint quat_keyframe_segment(uint key_count, float t) {
  uint lo = 0u;
  uint hi = key_count - 1u;
  while (hi - lo > 1u) {
    uint mid = (lo + hi) >> 1;
    if (quat_keyframe_before(keyframe_time(mid), keyframe_time_lo(mid), t)) lo = mid; else hi = mid;
  }
  return lo;
}

// The fraction of the way through a segment: u = (t - t_start) inv_dt + shift, where t_start is
// the segment's start time rounded to float, inv_dt = 1 / (t_end - t_start) and shift =
// (t_start_float - t_start) inv_dt, both from the double times (so rounding the keyframe time to
// float costs nothing). t - t_start is exact for t in the segment's vicinity (Sterbenz) or
// rounded by eps/2; error of u <= 1.5 FLT_EPSILON max(|u|, 1).
// Bound: <= 1.5 eps max(|u|, 1). Builtins: none.
float quat_keyframe_fraction(float t, float t_start, float inv_dt, float shift) {
  return (t - t_start) * inv_dt + shift;
}

// Slerp on one segment's arc (unit a at u = 0, b at u = 1 on the shortest path, Omega, sinc Omega)
// at fraction u: quat_slerp_arc. Clamped queries give u in [0, 1]; within rounding otherwise.
// Bound: angle <= 8e-7 rad and | |q| - 1 | <= 4 eps. Builtins: sin, sqrt, dot.
vec4 quat_keyframe_slerp(vec4 a, vec4 b, float omega, float sinc_omega, float u) {
  return quat_slerp_arc(a, b, omega, sinc_omega, u);
}

#endif  // VKROT_QUAT_TRAJECTORY_GLSL
