// quat_rodrigues.glsl — axis–angle rotations: Rodrigues' formula and the quaternion of an
// axis–angle (GLSL 4.50). Conventions: quat_algebra.glsl; angles in radians, counter-clockwise
// positive about the axis (right-handed); the axis need not be unit length.

#ifndef VKROT_QUAT_RODRIGUES_GLSL
#define VKROT_QUAT_RODRIGUES_GLSL

#include "quat_algebra.glsl"

// Rodrigues' rotation of p about the unit axis k, given c = cos(angle), s = sin(angle) and
// omc = 1 - cos(angle) (pass 2 sin^2(angle/2): accurate for small angles, unlike 1 - c).
// Bound: <= 8 eps |p| for c, s, omc rounded from double. Builtins: cross, dot.
vec3 rodrigues_rotate(vec3 k, float c, float s, float omc, vec3 p) {
  return p * c + cross(k, p) * s + k * (dot(k, p) * omc);
}

// Rodrigues' rotation of p by `angle` radians about `axis` (any length). A zero axis leaves p
// unchanged when angle == 0 and gives NaN otherwise. Relies on the driver's sin/cos being within
// 1 eps absolute (lavapipe: 7e-8) for |angle| <= 2 pi.
// Bound: <= 8 eps |p|. Builtins: sin, cos, sqrt, dot, cross.
vec3 rodrigues_rotate_axis_angle(vec3 axis, float angle, vec3 p) {
  if (axis == vec3(0.0)) return angle == 0.0 ? p : vec3(quat_nan());
  vec3 a = axis * quat_safe_scale(dot(axis, axis), vec4(axis, 0.0));
  vec3 k = a / sqrt(dot(a, a));
  float h = sin(0.5 * angle);
  return rodrigues_rotate(k, cos(angle), sin(angle), 2.0 * h * h, p);
}

// Quaternion (axis * sin(angle/2), cos(angle/2)), stored (x, y, z, w), for `angle` radians about
// `axis` (any length). A zero axis gives the identity when angle == 0 and NaN otherwise.
// Bound: rot. err <= 4e-7 rad for |angle| <= 2 pi (driver sin/cos). Builtins: sin, cos, length.
vec4 quat_from_axis_angle(vec3 axis, float angle) {
  if (axis == vec3(0.0)) return angle == 0.0 ? quat_identity() : vec4(quat_nan());
  vec3 a = axis * quat_safe_scale(dot(axis, axis), vec4(axis, 0.0));
  return vec4(a * (sin(0.5 * angle) / length(a)), cos(0.5 * angle));
}

#endif  // VKROT_QUAT_RODRIGUES_GLSL
