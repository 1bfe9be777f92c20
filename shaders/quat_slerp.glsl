// quat_slerp.glsl — spherical and normalised linear interpolation of rotations (GLSL 4.50).
// Conventions: quat_algebra.glsl. Slerp's angle error is measured on the unit 3-sphere (half
// the angle of the 3-D rotation between result and exact slerp). The driver's acos/atan are
// never called.

#ifndef VKROT_QUAT_SLERP_GLSL
#define VKROT_QUAT_SLERP_GLSL

#include "quat_algebra.glsl"
#include "quat_trig.glsl"

// Slerp from q0 (t = 0) to q1 (t = 1), both (x, y, z, w) of any non-zero length (normalised
// first); `shortest` negates q1 when dot(q0, q1) < 0. t outside [0, 1] extrapolates along the
// same great circle. Omega = 2 atan2(|q1 - q0|, |q1 + q0|), weights (1-t) sinc((1-t) Omega) /
// sinc(Omega) and t sinc(t Omega) / sinc(Omega): no lerp switch at small angles; renormalised.
// Accurate from 1e-7 rad up to antipodal inputs for t in [-0.5, 1.5]; a direct (long) path
// beyond pi/2 is ill-conditioned (error grows as 1/sin(Omega)).
// Bound: angle <= 4e-7 rad and | |q| - 1 | <= 4 eps. Builtins: sin, sqrt, length, dot.
vec4 quat_slerp(vec4 q0, vec4 q1, float t, bool shortest) {
  vec4 a = quat_normalize(q0);
  vec4 b = quat_normalize(q1);
  if (shortest && dot(a, b) < 0.0) b = -b;
  float omega = 2.0 * quat_atan2_nonneg(length(b - a), length(b + a));
  float u = 1.0 - t;
  float sinc_omega = quat_sinc(omega);
  float w0 = u * quat_sinc(u * omega) / sinc_omega;
  float w1 = t * quat_sinc(t * omega) / sinc_omega;
  return quat_normalize(w0 * a + w1 * b);
}

// Slerp at t along an arc set up once for many t (in double, on the host, where possible): unit
// endpoints a (t = 0) and b (t = 1; already negated for the shortest path), Omega = the angle
// between them on the unit sphere (radians) and sinc(Omega) = sin(Omega)/Omega.
// Bound: angle <= 4e-7 rad and | |q| - 1 | <= 4 eps (as quat_slerp). Builtins: sin, sqrt, dot.
vec4 quat_slerp_arc(vec4 a, vec4 b, float omega, float sinc_omega, float t) {
  float u = 1.0 - t;
  float w0 = u * quat_sinc(u * omega) / sinc_omega;
  float w1 = t * quat_sinc(t * omega) / sinc_omega;
  return quat_normalize(w0 * a + w1 * b);
}

// Normalised linear interpolation normalize((1-t) q0 + t q1), (x, y, z, w), with q1 negated when
// `shortest` and dot(q0, q1) < 0. Cheaper than slerp; the angle is not linear in t.
// Bound: <= 4 eps cond per component, cond = (|1-t||q0| + |t||q1|) / |(1-t) q0 + t q1|. Builtins: dot, sqrt.
vec4 quat_nlerp(vec4 q0, vec4 q1, float t, bool shortest) {
  if (shortest && dot(q0, q1) < 0.0) q1 = -q1;
  return quat_normalize((1.0 - t) * q0 + t * q1);
}

#endif  // VKROT_QUAT_SLERP_GLSL
