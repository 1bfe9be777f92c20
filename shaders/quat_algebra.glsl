// quat_algebra.glsl — quaternion algebra: constants, identity, Hamilton product, conjugate,
// inverse, normalisation (GLSL 4.50, Vulkan or OpenGL; no buffers, no uniforms).
// Conventions of every vkrot/*.glsl file: a quaternion is a vec4 (x, y, z, w), .xyz the vector
// part, .w the scalar (glm::quat / Eigen memory order); Hamilton product, right-handed,
// counter-clockwise positive angles in radians. Bounds are float32 errors against a double
// reference on the same float inputs; `vkrot selftest` measures each one on a device
// (docs/glsl-reference.md). Each function names the driver builtins it relies on.

#ifndef VKROT_QUAT_ALGEBRA_GLSL
#define VKROT_QUAT_ALGEBRA_GLSL

const float QUAT_PI = 3.14159265358979323846;
const float QUAT_PI_2 = 1.57079632679489661923;
const float QUAT_PI_4 = 0.78539816339744830962;

// A quiet NaN, the result of degenerate inputs.
// Bound: exact. Builtins: uintBitsToFloat.
float quat_nan() { return uintBitsToFloat(0x7fc00000u); }

// Identity rotation (0, 0, 0, 1), stored x, y, z, w.
// Bound: exact. Builtins: none.
vec4 quat_identity() { return vec4(0.0, 0.0, 0.0, 1.0); }

// Hamilton product a·b (x, y, z, w): the rotation b followed by a; not renormalised, |a·b| = |a| |b|.
// Bound: <= 4 eps |a||b| per component, for |a||b| >= 1e-30 (no subnormal products). Builtins: cross, dot.
vec4 quat_mul(vec4 a, vec4 b) {
  return vec4(a.w * b.xyz + b.w * a.xyz + cross(a.xyz, b.xyz), a.w * b.w - dot(a.xyz, b.xyz));
}

// Conjugate (-x, -y, -z, w): the inverse of a unit quaternion.
// Bound: exact. Builtins: none.
vec4 quat_conjugate(vec4 q) { return vec4(-q.xyz, q.w); }

// Factor f such that v * f has a squared length in a safe range, or 1 when it already has.
// Guards the squared norm against underflow (|v| < 1e-15) and overflow (|v| > 1e15); a zero, NaN
// or Inf input gives a non-finite factor (0 -> 1/0), so the caller's result is non-finite too.
// Bound: 1 or 1/max|v_i| within 3 eps (the division's rounding). Builtins: abs, max.
float quat_safe_scale(float n2, vec4 v) {
  if (n2 >= 1e-30 && n2 <= 1e30) return 1.0;
  vec4 a = abs(v);
  return 1.0 / max(max(a.x, a.y), max(a.z, a.w));
}

// Inverse q^-1 = conj(q) / |q|^2 (x, y, z, w), any non-zero |q| from 1e-30 to 1e30. A zero
// quaternion gives non-finite components.
// Bound: <= 4 eps / |q| per component. Builtins: dot, abs, max.
vec4 quat_inverse(vec4 q) {
  float f = quat_safe_scale(dot(q, q), q);
  vec4 s = q * f;
  return quat_conjugate(s) * (f / dot(s, s));
}

// q / |q| (x, y, z, w). A zero or non-finite q gives non-finite components.
// Bound: <= 3 eps per component (absolute). Builtins: dot, sqrt.
vec4 quat_normalize(vec4 q) {
  vec4 s = q * quat_safe_scale(dot(q, q), q);
  return s / sqrt(dot(s, s));
}

#endif  // VKROT_QUAT_ALGEBRA_GLSL
