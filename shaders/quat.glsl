// quat.glsl — a self-contained GLSL library for quaternion work (GLSL 4.50, Vulkan or OpenGL).
//
// Conventions
//   * A quaternion is a vec4 holding (x, y, z, w): .xyz is the vector part, .w the scalar part —
//     the memory order of glm::quat and Eigen::Quaternion.
//   * Hamilton product; quat_mul(a, b) applies b first, then a (as matrices A·B do).
//   * Right-handed, counter-clockwise positive angles, in radians.
//   * Rotation by a non-unit quaternion q is rotation by q/|q| (the true sandwich q p q^-1).
//
// Accuracy (float32, against a double-precision reference on the same float inputs; measured
// numbers are in the project's README):
//   * quat_rotate / quat_rotate_unit: error <= 8 * FLT_EPSILON * |p| per point.
//   * quat_slerp (shortest path): angle error <= 4e-7 rad on the unit 3-sphere (half the angle of
//     the rotation between result and exact slerp), | |q| - 1 | <= 4 * FLT_EPSILON, for angles
//     from 1e-7 rad up to antipodal inputs and t in [-0.5, 1.5]. A direct (long) path beyond
//     pi/2 is ill-conditioned: its error grows as 1/sin(Omega). The driver's acos/atan are
//     never called (on some drivers they are thousands of ULP off); quat_atan2_nonneg below is
//     a polynomial with <= 3.5 ULP error.
//   * A NaN or Inf in an input yields a non-finite output for that call, never a finite wrong one.
//
// No function here reads buffers or uniforms; copy this file as-is into other projects.

#ifndef VKROT_QUAT_GLSL
#define VKROT_QUAT_GLSL

const float QUAT_PI = 3.14159265358979323846;
const float QUAT_PI_2 = 1.57079632679489661923;
const float QUAT_PI_4 = 0.78539816339744830962;
// A quiet NaN, the result of degenerate inputs.
float quat_nan() { return uintBitsToFloat(0x7fc00000u); }

// Identity rotation (0, 0, 0, 1).
vec4 quat_identity() { return vec4(0.0, 0.0, 0.0, 1.0); }

// Hamilton product a·b: the rotation b followed by a. Exact up to rounding (<= 2 ULP per
// component of |a||b|); not renormalised, so |a·b| = |a| |b|.
vec4 quat_mul(vec4 a, vec4 b) {
  return vec4(a.w * b.xyz + b.w * a.xyz + cross(a.xyz, b.xyz), a.w * b.w - dot(a.xyz, b.xyz));
}

// Conjugate (-x, -y, -z, w): the inverse of a unit quaternion.
vec4 quat_conjugate(vec4 q) { return vec4(-q.xyz, q.w); }

// Factor f such that v * f has a squared length in a safe range, or 1 when it already has.
// Guards the squared norm against underflow (|v| < 1e-15) and overflow (|v| > 1e15); a zero, NaN
// or Inf input gives a non-finite factor (0 -> 1/0), so the caller's result is non-finite too.
float quat_safe_scale(float n2, vec4 v) {
  if (n2 >= 1e-30 && n2 <= 1e30) return 1.0;
  vec4 a = abs(v);
  return 1.0 / max(max(a.x, a.y), max(a.z, a.w));
}

// Inverse q^-1 = conj(q) / |q|^2. A zero quaternion gives non-finite components.
vec4 quat_inverse(vec4 q) {
  float f = quat_safe_scale(dot(q, q), q);
  vec4 s = q * f;
  return quat_conjugate(s) * (f / dot(s, s));
}

// q / |q| (error <= 2 ULP per component). A zero or non-finite q gives non-finite components.
vec4 quat_normalize(vec4 q) {
  vec4 s = q * quat_safe_scale(dot(q, q), q);
  return s / sqrt(dot(s, s));
}

// Rotate p by a unit quaternion q: p + w t + v × t with t = 2 v × p (the sandwich q p q^-1
// expanded; 15 multiplies). Error <= 4.1 FLT_EPSILON |p| measured for |q| = 1 exactly.
vec3 quat_rotate_unit(vec4 q, vec3 p) {
  vec3 t = 2.0 * cross(q.xyz, p);
  return p + q.w * t + cross(q.xyz, t);
}

// Rotate p by any non-zero quaternion q, as by q/|q|: the same formula with t = (2/|q|^2) v × p,
// so no square root is taken. Error <= 8 FLT_EPSILON |p|.
vec3 quat_rotate(vec4 q, vec3 p) {
  vec4 s = q * quat_safe_scale(dot(q, q), q);
  vec3 t = (2.0 / dot(s, s)) * cross(s.xyz, p);
  return p + s.w * t + cross(s.xyz, t);
}

// Rodrigues' rotation of p about the unit axis k, given c = cos(angle), s = sin(angle) and
// omc = 1 - cos(angle) (pass 2 sin^2(angle/2): accurate for small angles, unlike 1 - c).
vec3 rodrigues_rotate(vec3 k, float c, float s, float omc, vec3 p) {
  return p * c + cross(k, p) * s + k * (dot(k, p) * omc);
}

// Rodrigues' rotation of p by `angle` radians about `axis` (any length). A zero axis leaves p
// unchanged when angle == 0 and gives NaN otherwise; the driver's sin/cos are used (on lavapipe
// within 7e-8 absolute).
vec3 rodrigues_rotate_axis_angle(vec3 axis, float angle, vec3 p) {
  if (axis == vec3(0.0)) return angle == 0.0 ? p : vec3(quat_nan());
  vec3 a = axis * quat_safe_scale(dot(axis, axis), vec4(axis, 0.0));
  vec3 k = a / sqrt(dot(a, a));
  float h = sin(0.5 * angle);
  return rodrigues_rotate(k, cos(angle), sin(angle), 2.0 * h * h, p);
}

// Quaternion (axis * sin(angle/2), cos(angle/2)) for `angle` radians about `axis` (any length).
// A zero axis gives the identity when angle == 0 and NaN otherwise.
vec4 quat_from_axis_angle(vec3 axis, float angle) {
  if (axis == vec3(0.0)) return angle == 0.0 ? quat_identity() : vec4(quat_nan());
  vec3 a = axis * quat_safe_scale(dot(axis, axis), vec4(axis, 0.0));
  return vec4(a * (sin(0.5 * angle) / length(a)), cos(0.5 * angle));
}

// atan(z) for |z| <= tan(pi/8): odd minimax polynomial, ~1 ULP. Coefficients of Cephes' atanf
// (S. L. Moshier, Cephes Math Library 2.2).
float quat_atan_core(float z) {
  float z2 = z * z;
  float p = ((8.05374449538e-2 * z2 - 1.38776856032e-1) * z2 + 1.99777106478e-1) * z2
            - 3.33329491539e-1;
  return z + z * z2 * p;
}

// atan(z) for z in [0, 1], <= 3.5 ULP (3.1 measured; rounding pi/4 costs one): reduces
// z > tan(pi/8) by atan(z) = pi/4 + atan((z-1)/(z+1)).
float quat_atan01(float z) {
  return z > 0.41421356237 ? QUAT_PI_4 + quat_atan_core((z - 1.0) / (z + 1.0)) : quat_atan_core(z);
}

// atan2(y, x) for y >= 0, x >= 0 (lengths), in [0, pi/2], <= 3.5 ULP; atan2(0, 0) = 0. Used instead
// of the driver's atan, whose accuracy Vulkan does not bound tightly.
float quat_atan2_nonneg(float y, float x) {
  if (y <= x) return x == 0.0 ? 0.0 : quat_atan01(y / x);
  return QUAT_PI_2 - quat_atan01(x / y);
}

// sin(x)/x, with sinc(0) = 1; Taylor series for |x| < 0.25 (truncation < 5e-11), else sin(x)/x.
float quat_sinc(float x) {
  if (abs(x) < 0.25) {
    float x2 = x * x;
    return 1.0 - x2 * (1.0 / 6.0) * (1.0 - x2 * (1.0 / 20.0) * (1.0 - x2 * (1.0 / 42.0)));
  }
  return sin(x) / x;
}

// Spherical linear interpolation from q0 (t = 0) to q1 (t = 1); inputs of any non-zero length
// are normalised first. With `shortest`, q1 is negated when dot(q0, q1) < 0, so the path is the
// shorter of the two rotations. t outside [0, 1] extrapolates along the same great circle.
// The angle is Omega = 2 atan2(|q1 - q0|, |q1 + q0|) (well conditioned everywhere) and the
// weights sin((1-t) Omega)/sin Omega = (1-t) sinc((1-t) Omega)/sinc(Omega) and likewise for t,
// so there is no switch to lerp at small angles; the result is renormalised.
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
// between them on the unit sphere and sinc(Omega) = sin(Omega)/Omega. The weights and accuracy
// are those of quat_slerp (which is this after setting up the arc in float).
vec4 quat_slerp_arc(vec4 a, vec4 b, float omega, float sinc_omega, float t) {
  float u = 1.0 - t;
  float w0 = u * quat_sinc(u * omega) / sinc_omega;
  float w1 = t * quat_sinc(t * omega) / sinc_omega;
  return quat_normalize(w0 * a + w1 * b);
}

// Normalised linear interpolation: normalize((1-t) q0 + t q1), with q1 negated when `shortest`
// and dot(q0, q1) < 0. Cheaper than slerp; the angle is not linear in t.
vec4 quat_nlerp(vec4 q0, vec4 q1, float t, bool shortest) {
  if (shortest && dot(q0, q1) < 0.0) q1 = -q1;
  return quat_normalize((1.0 - t) * q0 + t * q1);
}

#endif  // VKROT_QUAT_GLSL
