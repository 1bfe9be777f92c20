// quat_convert.glsl — rotation conversions and element-wise quaternion operations (GLSL 4.50),
// built on quat_algebra.glsl and quat_trig.glsl (it includes them). Conventions are quat_algebra.glsl's: quaternions (x, y, z, w),
// Hamilton product, right-handed, radians. Matrices are row-major arrays r(i, j) = m[3 i + j]
// with p' = R p. Bounds are float32 errors against a long-double oracle on the same float
// inputs, measured over >= 1 M seeded cases plus edge cases (tests/convert_*_test.cpp; the
// measured maxima are in the README). "rot. err" is the angle of the rotation between the
// result and the exact one (radians). The driver's acos/atan are never called; sin/cos are the
// driver's (on lavapipe within 7e-8 absolute for the half angles used here).
#ifndef VKROT_QUAT_CONVERT_GLSL
#define VKROT_QUAT_CONVERT_GLSL

#include "quat_algebra.glsl"
#include "quat_trig.glsl"

// atan2(y, x) over the whole plane, in (-pi, pi] (atan2(+-0, x < 0) = pi): quat_atan2_nonneg
// reflected; <= 4 ULP of pi.
// Bound: <= 4 ULP of pi (9.5e-7 rad) absolute. Builtins: abs.
float qc_atan2(float y, float x) {
  float r = quat_atan2_nonneg(abs(y), abs(x));
  if (x < 0.0) r = QUAT_PI - r;
  return y < 0.0 ? -r : r;
}

// Largest |component| of v, for scaling before a length (no under/overflow of the squares).
// Bound: exact. Builtins: abs, max.
float qc_max_abs(vec3 v) { return max(abs(v.x), max(abs(v.y), abs(v.z))); }

// |v| without under/overflow of the squares; 0 for v == 0.
// Bound: <= 2 eps |v|. Builtins: abs, max, length.
float qc_length(vec3 v) {
  float m = qc_max_abs(v);
  return m > 0.0 ? m * length(v / m) : 0.0;
}

// Row-major rotation matrix of q/|q| (q of any non-zero length; normalised first).
// Error <= 5 FLT_EPSILON per entry for unit q rounded to float (4.2 measured); a q far from unit
// length adds its normalisation's error (5.6 eps measured on lavapipe, 5.3 on the CPU reference).
// Bound: <= 5 eps per entry (unit q). Builtins: dot, sqrt.
void qc_matrix_from_quat(vec4 q, out float m[9]) {
  q = quat_normalize(q);
  float x = q.x, y = q.y, z = q.z, w = q.w;
  m[0] = 1.0 - 2.0 * (y * y + z * z); m[1] = 2.0 * (x * y - w * z); m[2] = 2.0 * (x * z + w * y);
  m[3] = 2.0 * (x * y + w * z); m[4] = 1.0 - 2.0 * (x * x + z * z); m[5] = 2.0 * (y * z - w * x);
  m[6] = 2.0 * (x * z - w * y); m[7] = 2.0 * (y * z + w * x); m[8] = 1.0 - 2.0 * (x * x + y * y);
}

// Unit quaternion (w >= 0) of the rotation nearest to the row-major matrix m (any uniform
// positive scale). m is divided by its largest entry and then by its RMS column length, then
// projected onto the rotations by three Newton–Schulz steps X <- X (3 I - X^T X) / 2 (they
// converge to the orthogonal polar factor, the nearest rotation in the Frobenius norm, while
// ||X^T X - I|| < 1; from 0.1 they reach float precision), then read by Shepperd's method
// (pivot on the largest of the trace and the diagonal: accurate for every angle) and
// normalised. Rot. err <= 1.2e-6 rad for orthonormal input (float-rounded rotation matrices)
// and input within ||M^T M - I|| <= 0.1 of one. A matrix with det < 0 or far from orthogonal
// gives a unit quaternion of no particular meaning; a zero or non-finite one gives NaN. (The
// C++ reference and CpuFast skip the steps for a matrix whose X^T X - I is within 4 eps per
// entry; the same bound holds for them.)
// Bound: rot. err <= 1.2e-6 rad. Builtins: sqrt, abs, max, transpose.
vec4 qc_quat_from_matrix(float m[9]) {
  mat3 x = mat3(m[0], m[3], m[6], m[1], m[4], m[7], m[2], m[5], m[8]);  // columns
  float big = max(qc_max_abs(x[0]), max(qc_max_abs(x[1]), qc_max_abs(x[2])));
  x = x * (1.0 / big);
  float rms = sqrt((dot(x[0], x[0]) + dot(x[1], x[1]) + dot(x[2], x[2])) / 3.0);
  x = x * (1.0 / rms);
  for (int k = 0; k < 3; ++k) x = x * (1.5 * mat3(1.0) - 0.5 * (transpose(x) * x));
  // r(i, j) = x[j][i]
  float t = x[0][0] + x[1][1] + x[2][2];
  vec4 q;
  if (t >= x[0][0] && t >= x[1][1] && t >= x[2][2]) {
    float s = 2.0 * sqrt(1.0 + t);
    q = vec4((x[1][2] - x[2][1]) / s, (x[2][0] - x[0][2]) / s, (x[0][1] - x[1][0]) / s, 0.25 * s);
  } else if (x[0][0] >= x[1][1] && x[0][0] >= x[2][2]) {
    float s = 2.0 * sqrt(1.0 + x[0][0] - x[1][1] - x[2][2]);
    q = vec4(0.25 * s, (x[1][0] + x[0][1]) / s, (x[2][0] + x[0][2]) / s, (x[1][2] - x[2][1]) / s);
  } else if (x[1][1] >= x[2][2]) {
    float s = 2.0 * sqrt(1.0 + x[1][1] - x[0][0] - x[2][2]);
    q = vec4((x[1][0] + x[0][1]) / s, 0.25 * s, (x[2][1] + x[1][2]) / s, (x[2][0] - x[0][2]) / s);
  } else {
    float s = 2.0 * sqrt(1.0 + x[2][2] - x[0][0] - x[1][1]);
    q = vec4((x[2][0] + x[0][2]) / s, (x[2][1] + x[1][2]) / s, 0.25 * s, (x[0][1] - x[1][0]) / s);
  }
  if (q.w < 0.0) q = -q;
  return quat_normalize(q);
}

// Rotation vector (axis * angle, angle in [0, pi]) of q/|q|, taking w >= 0: angle =
// 2 atan2(|v|, w) and factor angle/|v| (2/w when |v| is 0), so it stays exact near 0 and near
// pi. Error <= 4 FLT_EPSILON * max(1, angle) (absolute, per component).
// Bound: <= 4 eps max(1, angle) per component. Builtins: sqrt, length, dot.
vec3 qc_rotvec_from_quat(vec4 q) {
  q = quat_normalize(q);
  if (q.w < 0.0) q = -q;
  float s = qc_length(q.xyz);
  float angle = 2.0 * quat_atan2_nonneg(s, q.w);
  return q.xyz * (s > 0.0 ? angle / s : 2.0 / q.w);
}

// Unit quaternion of the rotation vector r (angle |r| about r/|r|): (r sinc(|r|/2) / 2,
// cos(|r|/2)), renormalised; the series of quat_sinc below 0.25 makes it exact near 0.
// Rot. err <= 1.2e-6 rad for |r| <= 2 pi.
// Bound: rot. err <= 1.2e-6 rad for |r| <= 2 pi. Builtins: cos, sin, sqrt, length.
vec4 qc_quat_from_rotvec(vec3 r) {
  float h = 0.5 * qc_length(r);
  return quat_normalize(vec4(r * (0.5 * quat_sinc(h)), cos(h)));
}

// Axis and angle of q/|q| (w >= 0 taken): vec4(unit axis, angle in [0, pi]); the identity gives
// axis (1, 0, 0). Angle error <= 3 FLT_EPSILON * pi absolute; axis error <= 2 FLT_EPSILON / sin(angle/2)
// relative to the exact axis (the axis itself is ill-conditioned near the identity).
// Bound: angle <= 3 eps pi absolute; axis <= 2 eps / sin(angle/2). Builtins: sqrt, length.
vec4 qc_axis_angle_from_quat(vec4 q) {
  q = quat_normalize(q);
  if (q.w < 0.0) q = -q;
  float s = qc_length(q.xyz);
  if (s == 0.0) return vec4(1.0, 0.0, 0.0, 0.0);
  return vec4(q.xyz / s, 2.0 * quat_atan2_nonneg(s, q.w));
}

// Elementary rotation (x, y, z, w) by `angle` radians about basis axis `axis` (0 = x, 1 = y, 2 = z).
// Bound: the driver's sin/cos of angle/2 (selftest: 2 eps absolute per component). Builtins: sin, cos.
vec4 qc_elementary(uint axis, float angle) {
  vec4 q = vec4(0.0, 0.0, 0.0, cos(0.5 * angle));
  q[axis] = sin(0.5 * angle);
  return q;
}

// Quaternion of Euler angles e (radians) about axes a0, a1, a2: intrinsic R = R0 R1 R2 (about
// the moving axes), extrinsic R = R2 R1 R0 (about the fixed axes). Rot. err <= 6e-7 rad for
// angles within [-2 pi, 2 pi].
// Bound: rot. err <= 6e-7 rad for angles in [-2 pi, 2 pi]. Builtins: sin, cos, sqrt.
vec4 qc_quat_from_euler(uvec3 axes, bool intrinsic, vec3 e) {
  vec4 q0 = qc_elementary(axes.x, e.x), q1 = qc_elementary(axes.y, e.y), q2 = qc_elementary(axes.z, e.z);
  return quat_normalize(intrinsic ? quat_mul(quat_mul(q0, q1), q2) : quat_mul(quat_mul(q2, q1), q0));
}

// Euler angles of q/|q| in the sequence (axes, intrinsic) by Bernardes and Viollet's direct
// method (PLoS ONE 17(11), 2022; SciPy's as_euler), the formulas of vkrot::ref::toEuler. The
// middle angle is in [-pi/2, pi/2] (Tait–Bryan) or [0, pi] (proper Euler), the others in
// (-pi, pi]. At gimbal lock (the middle angle within ~FLT_EPSILON of a limit) the third angle
// is 0, the first carries the rest, and `locked` is set. Rot. err of the angles read back
// <= 1.5e-6 rad everywhere, lock included; each angle away from lock <= 2e-6 / cos-distance.
// Bound: rot. err of the angles read back <= 1.5e-6 rad. Builtins: sqrt, length, abs.
vec3 qc_euler_from_quat(uvec3 axes, bool intrinsic, vec4 q, out bool locked) {
  vec4 n = quat_normalize(q);
  bool proper = axes.x == axes.z;
  uint i = intrinsic ? axes.z : axes.x;
  uint j = axes.y;
  uint k = proper ? 3u - i - j : (intrinsic ? axes.x : axes.z);
  int ii = int(i), jj = int(j), kk = int(k);
  float sgn = float((ii - jj) * (jj - kk) * (kk - ii) / 2);
  float a, b, c, d;
  if (proper) {
    a = n.w; b = n[i]; c = n[j]; d = sgn * n[k];
  } else {
    a = n.w - n[j]; b = n[i] + sgn * n[k]; c = n[j] + n.w; d = sgn * n[k] - n[i];
  }
  float hab = length(vec2(a, b));
  float hcd = length(vec2(c, d));
  float half_sum = qc_atan2(b, a);
  float half_diff = qc_atan2(d, c);
  const float eps = 1.1920928955078125e-7;
  float middle, first, last;
  locked = true;
  if (hcd <= eps * hab) {
    middle = 0.0;
    first = intrinsic ? 0.0 : 2.0 * half_sum;
    last = intrinsic ? 2.0 * half_sum : 0.0;
  } else if (hab <= eps * hcd) {
    middle = QUAT_PI;
    first = intrinsic ? 0.0 : -2.0 * half_diff;
    last = intrinsic ? 2.0 * half_diff : 0.0;
  } else {
    locked = false;
    middle = 2.0 * quat_atan2_nonneg(hcd, hab);
    first = half_sum - half_diff;
    last = half_sum + half_diff;
  }
  if (!proper) {
    last *= sgn;
    middle -= QUAT_PI_2;
  }
  // into (-pi, pi]
  if (first > QUAT_PI) first -= 2.0 * QUAT_PI; else if (first <= -QUAT_PI) first += 2.0 * QUAT_PI;
  if (last > QUAT_PI) last -= 2.0 * QUAT_PI; else if (last <= -QUAT_PI) last += 2.0 * QUAT_PI;
  // extrinsic (first about axis i, last about k); intrinsic reverses the order
  return intrinsic ? vec3(last, middle, first) : vec3(first, middle, last);
}

// Angle (radians, [0, pi]) of the rotation a^-1 b between q/|q| rotations: 4 atan2(|a - b|,
// |a + b|) after b is flipped to dot(a, b) >= 0 (well conditioned at 0 and pi). Error <=
// 8 FLT_EPSILON absolute.
// Bound: <= 8 eps absolute (radians). Builtins: sqrt, length, dot.
float qc_angle_between(vec4 a, vec4 b) {
  a = quat_normalize(a);
  b = quat_normalize(b);
  if (dot(a, b) < 0.0) b = -b;
  return 4.0 * quat_atan2_nonneg(length(a - b), length(a + b));
}

// Shortest-arc unit quaternion turning direction u onto direction v (any non-zero lengths), the
// formula of vkrot::ref::rotationBetween: half-angle sine and cosine from |u - v| and |u + v|,
// axis from the better-conditioned cross product. Opposite vectors: 180° about an axis
// perpendicular to u. A zero vector gives NaN. |R u - v| <= 1e-6 for unit u, v and the angle
// within 1e-6 rad of theirs, opposite vectors included.
// Bound: |R u - v| <= 1e-6 for unit u, v (angle within 1e-6 rad). Builtins: sqrt, length, cross, abs.
vec4 qc_rotation_between(vec3 u, vec3 v) {
  u = u / qc_length(u);
  v = v / qc_length(v);
  vec3 h = u + v;
  vec3 d = u - v;
  float hlen = length(h);
  float dlen = length(d);
  vec3 axis = dlen < hlen ? cross(d, u) : cross(u, h);
  if (axis == vec3(0.0)) {
    if (hlen >= dlen) return quat_identity();
    vec3 au = abs(u);
    vec3 e = vec3(0.0);
    e[au.x <= au.y && au.x <= au.z ? 0 : (au.y <= au.z ? 1 : 2)] = 1.0;
    axis = cross(u, e);
  }
  vec3 n = axis * (dlen / qc_length(axis));
  return quat_normalize(vec4(n, hlen));
}

#endif  // VKROT_QUAT_CONVERT_GLSL
