// quat_spline.glsl — smooth interpolation along keyframe rotations (GLSL 4.50): the cubic
// rotation spline with SciPy RotationSpline's definition, and GLM's squad.
// Conventions as quat.glsl (included first): quaternions (x, y, z, w), Hamilton product, unit
// keyframes, radians. Times are floats relative to the host's time origin; every per-segment
// constant (the spline's cubic coefficients, solved for C2 continuity; squad's control
// quaternions and arcs) is prepared in double on the host (ref::makeSplineTable,
// ref::makeSquadTable) and rounded to float once.
//
// The spline on segment s (keyframe q_s at u = 0): R = q_s exp(v), v(u) = ((C u + B) u + A) u a
// rotation vector cubic in the segment fraction u; angular velocity omega = J(v) v' in the
// rotating frame (dR/dt = R [omega]x, SciPy's spline(t, 1)), J = I - k1 [v]x + k2 [v]x^2;
// angular acceleration J(v) v'' + SciPy's non-linear term (spline(t, 2)).
//
// Accuracy (float32, against the long-double oracle of the same definition on the double
// keyframes and the float query; tests/traj_spline_test.cpp; measured maxima in the README):
//   * rotation: sphere angle (half the 3-D angle) <= 2e-6 rad, | |q| - 1 | <= 4 FLT_EPSILON,
//     for segments turning up to ~3 rad;
//   * angular velocity: |error| <= 2e-6 W, W the largest |v'| of the spline's knots (the
//     coefficients' float rounding, scaled by the rate);
//   * angular acceleration: |error| <= 2e-6 (W^2 + G), G the largest |v''| at the knots;
//   * squad: sphere angle <= 8e-7 rad against glm::squad in double on the same keyframes.
//
// The keyframe search reads times through keyframe_time(i) and keyframe_time_lo(i) (the time
// as a float pair hi + lo of the double time), which the including shader defines first.

#ifndef VKROT_QUAT_SPLINE_GLSL
#define VKROT_QUAT_SPLINE_GLSL

// The segment of query time t among K >= 2 keyframes (SciPy RotationSpline's choice:
// searchsorted(times, t, 'right') - 1, clipped to [0, K - 2]): the largest i in [0, K - 2]
// whose exact time hi + lo is <= t, or 0. A binary search: ceil(log2(K - 1)) steps. At an
// interior keyframe time it gives the segment that starts there (u = 0: the keyframe exactly).
uint quat_spline_segment(uint key_count, float t) {
  uint lo = 0u;
  uint hi = key_count - 1u;
  while (hi - lo > 1u) {
    uint mid = (lo + hi) >> 1;
    float h = keyframe_time(mid);
    if (h < t || (h == t && keyframe_time_lo(mid) <= 0.0)) lo = mid; else hi = mid;
  }
  return lo;
}

// exp of a rotation vector v (angle |v|, axis v/|v|) as a unit quaternion:
// (sin(|v|/2) v/|v|, cos(|v|/2)) = ((1/2) sinc(|v|/2) v, cos(|v|/2)). Exact at v = 0; error
// <= 2 FLT_EPSILON relative to |q| (sin, cos and quat_sinc as quat.glsl states them).
vec4 quat_spline_exp(vec3 v) {
  float theta = length(v);
  return vec4(0.5 * quat_sinc(0.5 * theta) * v, cos(0.5 * theta));
}

// The spline's coefficient functions of theta = |v| as (k1, k2, k1n, k2n):
//   k1  = (1 - cos theta) / theta^2 = sinc(theta/2)^2 / 2
//   k2  = (theta - sin theta) / theta^3
//   k1n = (2 (1 - cos theta) - theta sin theta) / theta^4
//   k2n = (-2 theta + 3 sin theta - theta cos theta) / theta^5
// Below theta = 2, where the closed forms cancel, their Taylor series in theta^2 (9 terms:
// truncation < 1e-9 relative in float); error a few FLT_EPSILON relative (each is well away
// from 0 for theta <= pi + 1).
vec4 quat_spline_coefficients(float theta) {
  float s = quat_sinc(0.5 * theta);
  float k1 = 0.5 * s * s;
  if (theta < 2.0) {
    float x = theta * theta;
    float k2 = 1.0 / 6.0 + x * (-1.0 / 120.0 + x * (1.0 / 5040.0 + x * (-1.0 / 362880.0 + x * (1.0 / 39916800.0
             + x * (-1.0 / 6227020800.0 + x * (1.0 / 1307674368000.0 + x * (-1.0 / 355687428096000.0
             + x * (1.0 / 121645100408832000.0))))))));
    float k1n = 2.0 / 24.0 + x * (-4.0 / 720.0 + x * (6.0 / 40320.0 + x * (-8.0 / 3628800.0 + x * (10.0 / 479001600.0
              + x * (-12.0 / 87178291200.0 + x * (14.0 / 20922789888000.0 + x * (-16.0 / 6402373705728000.0
              + x * (18.0 / 2432902008176640000.0))))))));
    float k2n = -2.0 / 120.0 + x * (4.0 / 5040.0 + x * (-6.0 / 362880.0 + x * (8.0 / 39916800.0
              + x * (-10.0 / 6227020800.0 + x * (12.0 / 1307674368000.0 + x * (-14.0 / 355687428096000.0
              + x * (16.0 / 121645100408832000.0 + x * (-18.0 / 51090942171709440000.0))))))));
    return vec4(k1, k2, k1n, k2n);
  }
  float sn = sin(theta);
  float cs = cos(theta);
  float t2 = theta * theta;
  return vec4(k1, (theta - sn) / (t2 * theta), (2.0 * k1 * t2 - theta * sn) / (t2 * t2),
              (-2.0 * theta + 3.0 * sn - theta * cs) / (t2 * t2 * theta));
}

// SciPy's angular rate from a rotation vector's derivative: (I - k1 [v]x + k2 [v]x^2) vd, with
// k = quat_spline_coefficients(|v|).
vec3 quat_spline_rate(vec3 v, vec3 vd, vec4 k) {
  vec3 cp = cross(v, vd);
  return vd - k.x * cp + k.y * cross(v, cp);
}

// SciPy's non-linear term of the angular acceleration: (v.vd) (k1n cp + k2n ccp) + k2 dccp with
// cp = v x vd, ccp = v x cp, dccp = vd x cp.
vec3 quat_spline_nonlinear(vec3 v, vec3 vd, vec4 k) {
  vec3 cp = cross(v, vd);
  vec3 ccp = cross(v, cp);
  vec3 dccp = cross(vd, cp);
  return dot(v, vd) * (k.z * cp + k.w * ccp) + k.y * dccp;
}

// The rotation vector and its first two derivatives (per unit time) on a segment at fraction u:
// v = ((C u + B) u + A) u, v' = ((3 C u + 2 B) u + A) inv_dt, v'' = (6 C u + 2 B) inv_dt^2.
void quat_spline_cubic(vec3 a, vec3 b, vec3 c, float inv_dt, float u, out vec3 v, out vec3 vd, out vec3 vdd) {
  v = ((c * u + b) * u + a) * u;
  vd = ((3.0 * c * u + 2.0 * b) * u + a) * inv_dt;
  vdd = (6.0 * c * u + 2.0 * b) * (inv_dt * inv_dt);
}

// GLM's squad on one segment: slerp(slerp(q_i, q_(i+1), u), slerp(s_i, s_(i+1), u), 2 u (1 - u)),
// every slerp on the direct arc (glm::mix), the first two on arcs set up on the host (a, b,
// Omega, sinc Omega as quat_slerp_arc takes them).
vec4 quat_squad(vec4 qa, vec4 qb, float omega_q, float sinc_q, vec4 sa, vec4 sb, float omega_s, float sinc_s,
                float u) {
  vec4 p = quat_slerp_arc(qa, qb, omega_q, sinc_q, u);
  vec4 r = quat_slerp_arc(sa, sb, omega_s, sinc_s, u);
  return quat_slerp(p, r, 2.0 * u * (1.0 - u), false);
}

#endif  // VKROT_QUAT_SPLINE_GLSL
