// Independent high-precision references for vkrot's tests (CPU and GPU): formulas other than the
// ones in shaders/quat.glsl, evaluated in long double and rounded to double, so an error that a
// shared formula would hide still shows. Header-only; glm and the standard library only.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdio>
#include <limits>
#include <string>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

namespace vkrot::test {

namespace detail {

using Real = long double;

struct Quat4 {
  Real x, y, z, w;
};

inline Quat4 widen(const glm::quat& q) { return {q.x, q.y, q.z, q.w}; }
inline Quat4 widen(const glm::dquat& q) { return {q.x, q.y, q.z, q.w}; }

inline glm::dquat narrow(const Quat4& q) {
  glm::dquat r;  // set by name: no reliance on glm's (w, x, y, z) constructor order
  r.x = static_cast<double>(q.x);
  r.y = static_cast<double>(q.y);
  r.z = static_cast<double>(q.z);
  r.w = static_cast<double>(q.w);
  return r;
}

inline Real dot(const Quat4& a, const Quat4& b) { return a.x * b.x + a.y * b.y + a.z * b.z + a.w * b.w; }

inline Quat4 normalized(const Quat4& q) {
  const Real n = std::sqrt(dot(q, q));  // no overflow: long double's range covers double's square
  return {q.x / n, q.y / n, q.z / n, q.w / n};
}

inline Quat4 negated(const Quat4& q) { return {-q.x, -q.y, -q.z, -q.w}; }

// Hamilton product in component form.
inline Quat4 hamilton(const Quat4& a, const Quat4& b) {
  return {a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
          a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
          a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w,
          a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z};
}

inline Real distance(const Quat4& a, const Quat4& b) {
  const Quat4 d{a.x - b.x, a.y - b.y, a.z - b.z, a.w - b.w};
  return std::sqrt(dot(d, d));
}

}  // namespace detail

// p rotated by q/|q| (q converted to double, normalised in long double) through the 3x3 rotation
// matrix, evaluated in long double and rounded to double.
inline glm::dvec3 rotateExact(const glm::quat& q, const glm::vec3& p) {
  using detail::Real;
  const detail::Quat4 u = detail::normalized(detail::widen(q));
  const Real x = u.x, y = u.y, z = u.z, w = u.w;
  const Real m[3][3] = {
      {1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)},
      {2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)},
      {2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)},
  };
  const Real v[3] = {p.x, p.y, p.z};
  glm::dvec3 r;
  for (int i = 0; i < 3; ++i) r[i] = static_cast<double>(m[i][0] * v[0] + m[i][1] * v[1] + m[i][2] * v[2]);
  return r;
}

// p rotated by `angle` radians about axis/|axis|: Rodrigues' formula in long double with
// 1 - cos = 2 sin^2(angle/2).
inline glm::dvec3 rodriguesExact(const glm::dvec3& axis, double angle, const glm::dvec3& p) {
  using detail::Real;
  const Real ax = axis.x, ay = axis.y, az = axis.z;
  const Real n = std::sqrt(ax * ax + ay * ay + az * az);
  const Real k[3] = {ax / n, ay / n, az / n};
  const Real v[3] = {p.x, p.y, p.z};
  const Real a = angle;
  const Real c = std::cos(a), s = std::sin(a), h = std::sin(a / 2), omc = 2 * h * h;
  const Real kxv[3] = {k[1] * v[2] - k[2] * v[1], k[2] * v[0] - k[0] * v[2], k[0] * v[1] - k[1] * v[0]};
  const Real kv = k[0] * v[0] + k[1] * v[1] + k[2] * v[2];
  glm::dvec3 r;
  for (int i = 0; i < 3; ++i) r[i] = static_cast<double>(v[i] * c + kxv[i] * s + k[i] * kv * omc);
  return r;
}
inline glm::dvec3 rodriguesExact(const glm::dvec3& axis, double angle, const glm::vec3& p) {
  return rodriguesExact(axis, angle, glm::dvec3(p));
}

namespace detail {

inline Quat4 slerpPower(const Quat4& q0, const Quat4& q1, Real t, bool shortest) {
  const Quat4 a = normalized(q0);
  Quat4 b = normalized(q1);
  if (shortest && dot(a, b) < 0) b = negated(b);
  const Quat4 r = hamilton({-a.x, -a.y, -a.z, a.w}, b);
  const Real vlen = std::sqrt(r.x * r.x + r.y * r.y + r.z * r.z);
  if (vlen == 0) {
    if (r.w > 0) return a;
    const Real nan = std::numeric_limits<Real>::quiet_NaN();
    return {nan, nan, nan, nan};
  }
  const Real half = std::atan2(vlen, r.w);  // half the rotation angle of r, in [0, pi]
  const Real s = std::sin(t * half) / vlen;
  const Quat4 power{r.x * s, r.y * s, r.z * s, std::cos(t * half)};
  return hamilton(a, power);
}

// u p u^-1 for a unit u, through the 3x3 rotation matrix, in long double.
inline void rotateByMatrix(const Quat4& u, const Real v[3], Real out[3]) {
  const Real x = u.x, y = u.y, z = u.z, w = u.w;
  const Real m[3][3] = {
      {1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)},
      {2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)},
      {2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)},
  };
  for (int i = 0; i < 3; ++i) out[i] = m[i][0] * v[0] + m[i][1] * v[1] + m[i][2] * v[2];
}

}  // namespace detail

// Slerp of the normalised inputs as q0 (q0^-1 q1)^t, the power taken through the axis and angle
// of q0^-1 q1 (angle by atan2), in long double. With `shortest`, q1 is negated when
// dot(q0, q1) < 0. Antipodal inputs without `shortest` have no defined path: NaN.
inline glm::dquat slerpExact(const glm::quat& q0, const glm::quat& q1, double t, bool shortest) {
  return detail::narrow(detail::slerpPower(detail::widen(q0), detail::widen(q1), t, shortest));
}
inline glm::dquat slerpExact(const glm::dquat& q0, const glm::dquat& q1, double t, bool shortest) {
  return detail::narrow(detail::slerpPower(detail::widen(q0), detail::widen(q1), t, shortest));
}

// R p + t for the rotation q/|q| (double q, normalised in long double) and translation t, in long
// double through the rotation matrix, rounded to double once at the end.
inline glm::dvec3 rigidExact(const glm::dquat& q, const glm::dvec3& t, const glm::dvec3& p) {
  using detail::Real;
  const Real v[3] = {p.x, p.y, p.z};
  Real r[3];
  detail::rotateByMatrix(detail::normalized(detail::widen(q)), v, r);
  return glm::dvec3(static_cast<double>(r[0] + t.x), static_cast<double>(r[1] + t.y),
                    static_cast<double>(r[2] + t.z));
}

// Pose interpolation applied to p, in long double: R(tau) p + t0 + tau (t1 - t0), R(tau) the
// shortest-path slerp q0 -> q1 as q0 (q0^-1 q1)^tau (slerpPower); the translation omitted
// when rotateOnly.
inline glm::dvec3 interpolatedExact(const glm::dquat& q0, const glm::dvec3& t0,
                                    const glm::dquat& q1, const glm::dvec3& t1, double tau,
                                    const glm::dvec3& p, bool rotateOnly = false) {
  using detail::Real;
  const detail::Quat4 u =
      detail::normalized(detail::slerpPower(detail::widen(q0), detail::widen(q1), tau, true));
  const Real v[3] = {p.x, p.y, p.z};
  Real r[3];
  detail::rotateByMatrix(u, v, r);
  glm::dvec3 out;
  for (int i = 0; i < 3; ++i) {
    const Real ti = rotateOnly ? Real(0) : Real(t0[i]) + Real(tau) * (Real(t1[i]) - Real(t0[i]));
    out[i] = static_cast<double>(r[i] + ti);
  }
  return out;
}

// The unit quaternion of `angle` radians about axis/|axis| (any finite non-zero double axis:
// long double's range holds the square of every double, subnormals included), in long double
// as (axis/|axis| sin(angle/2), cos(angle/2)), rounded to double.
inline glm::dquat axisAngleExact(const glm::dvec3& axis, double angle) {
  using detail::Real;
  const Real ax = axis.x, ay = axis.y, az = axis.z;
  const Real n = std::sqrt(ax * ax + ay * ay + az * az);
  const Real h = Real(angle) / 2, s = std::sin(h) / n;
  return detail::narrow({ax * s, ay * s, az * s, std::cos(h)});
}

// |v| in long double (no overflow or underflow for any double v), rounded to double.
inline double lengthExact(const glm::dvec3& v) {
  using detail::Real;
  const Real x = v.x, y = v.y, z = v.z;
  return static_cast<double>(std::sqrt(x * x + y * y + z * z));
}
// v/|v| in long double, rounded to double.
inline glm::dvec3 normalizedExact(const glm::dvec3& v) {
  using detail::Real;
  const Real x = v.x, y = v.y, z = v.z;
  const Real n = std::sqrt(x * x + y * y + z * z);
  return glm::dvec3(static_cast<double>(x / n), static_cast<double>(y / n), static_cast<double>(z / n));
}
inline double lengthExact(const glm::dquat& q) {
  const detail::Quat4 w = detail::widen(q);
  return static_cast<double>(std::sqrt(detail::dot(w, w)));
}

// M p / rms(M) for a row-major 3x3 M, rms(M) = sqrt(sum M_ij^2 / 3) (the rotation's action when
// M is a scaled rotation), in long double, rounded to double.
inline glm::dvec3 scaledMatrixActionExact(const double (&m)[9], const glm::dvec3& p) {
  using detail::Real;
  Real sum = 0;
  for (double e : m) sum += Real(e) * Real(e);
  const Real rms = std::sqrt(sum / 3);
  const Real v[3] = {p.x, p.y, p.z};
  glm::dvec3 r;
  for (int i = 0; i < 3; ++i) {
    r[i] = static_cast<double>((Real(m[3 * i]) * v[0] + Real(m[3 * i + 1]) * v[1] +
                                Real(m[3 * i + 2]) * v[2]) / rms);
  }
  return r;
}

// Hamilton product a * b (b first, then a) in long double, rounded to double.
inline glm::dquat composeExact(const glm::quat& a, const glm::quat& b) {
  return detail::narrow(detail::hamilton(detail::widen(a), detail::widen(b)));
}

// The error metric of vkrot's angle bounds (DESIGN.md's "angle error", e.g. slerp <= 4e-7 rad):
// the angle in radians between a/|a| and b/|b| on the unit sphere of quaternions, signs aligned
// first since q and -q are the same rotation: 2 atan2(|a - b|, |a + b|) = acos|a.b| without
// acos's ill-conditioning near 1. Note that this is HALF the angle of the 3-D rotation taking
// one to the other (a^-1 b turns by 2 acos|a.b|). 0 for equal rotations, at most pi/2; NaN if
// either input is NaN.
inline double rotationAngleBetween(const glm::dquat& a, const glm::dquat& b) {
  const detail::Quat4 u = detail::normalized(detail::widen(a));
  detail::Quat4 v = detail::normalized(detail::widen(b));
  if (detail::dot(u, v) < 0) v = detail::negated(v);
  const detail::Quat4 s{u.x + v.x, u.y + v.y, u.z + v.z, u.w + v.w};
  return static_cast<double>(2 * std::atan2(detail::distance(u, v), std::sqrt(detail::dot(s, s))));
}

// Maximum and mean of an error over many cases, and the index of the worst one. A NaN error
// counts as +Inf, so it always fails a bound on max().
struct ErrorStats {
  double max = 0, sum = 0;
  std::size_t count = 0, worst = 0;

  void add(double e, std::size_t index) {
    if (std::isnan(e)) e = std::numeric_limits<double>::infinity();
    if (count == 0 || e > max) {
      max = e;
      worst = index;
    }
    sum += e;
    ++count;
  }
  double mean() const { return count == 0 ? 0.0 : sum / static_cast<double>(count); }
  // "max 3.12 <unit>, mean 0.41 over 2000000 cases (worst: case 17)".
  std::string summary(const char* unit) const {
    char buf[160];
    std::snprintf(buf, sizeof buf, "max %.3g %s, mean %.3g over %zu cases (worst: case %zu)", max,
                  unit, mean(), count, worst);
    return buf;
  }
};

}  // namespace vkrot::test
