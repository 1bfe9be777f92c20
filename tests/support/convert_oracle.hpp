// The long-double oracle of the batched conversions (vkrot/convert.hpp): every formula in long
// double from the float inputs, independent of the kernels' (polar decomposition by Newton's
// iteration, Shepperd's reading, the libm's trigonometry).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>

#include "vkrot/reference.hpp"

namespace vkrot::test::oracle {

using L = long double;
inline constexpr L kPi = 3.141592653589793238462643383279502884L;

struct Q {
  L x = 0, y = 0, z = 0, w = 1;
};
using M = std::array<L, 9>;  // row-major

inline L dot(const Q& a, const Q& b) { return a.x * b.x + a.y * b.y + a.z * b.z + a.w * b.w; }
inline Q unit(const Q& q) {
  const L n = std::sqrt(dot(q, q));
  return {q.x / n, q.y / n, q.z / n, q.w / n};
}
inline Q neg(const Q& q) { return {-q.x, -q.y, -q.z, -q.w}; }
inline Q mul(const Q& a, const Q& b) {
  return {a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y, a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
          a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w, a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z};
}
inline Q of(const glm::quat& q) { return {q.x, q.y, q.z, q.w}; }
inline Q of(const float* xyzw) { return {xyzw[0], xyzw[1], xyzw[2], xyzw[3]}; }

// Angle of the rotation between unit-normalised a and b (either sign): 4 atan2(|a-b|, |a+b|).
inline L rotationError(const Q& qa, const Q& qb) {
  const Q a = unit(qa);
  Q b = unit(qb);
  if (dot(a, b) < 0) b = neg(b);
  const Q d{a.x - b.x, a.y - b.y, a.z - b.z, a.w - b.w};
  const Q s{a.x + b.x, a.y + b.y, a.z + b.z, a.w + b.w};
  return 4 * std::atan2(std::sqrt(dot(d, d)), std::sqrt(dot(s, s)));
}

inline M matrix(const Q& quat) {
  const Q q = unit(quat);
  const L x = q.x, y = q.y, z = q.z, w = q.w;
  return {1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
          2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
          2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)};
}

// The orthogonal polar factor of a non-singular matrix: X <- (X + X^-T) / 2 until it settles.
inline M polar(M x) {
  for (int it = 0; it < 60; ++it) {
    const L a = x[0], b = x[1], c = x[2], d = x[3], e = x[4], f = x[5], g = x[6], h = x[7], i = x[8];
    const L det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g);
    // X^-T = cofactor matrix / det
    const M cof = {e * i - f * h, -(d * i - f * g), d * h - e * g, -(b * i - c * h), a * i - c * g,
                   -(a * h - b * g), b * f - c * e, -(a * f - c * d), a * e - b * d};
    L change = 0;
    for (int k = 0; k < 9; ++k) {
      const L next = (x[k] + cof[k] / det) / 2;
      change = std::max(change, std::abs(next - x[k]));
      x[k] = next;
    }
    if (change < 1e-19L) break;
  }
  return x;
}

// Quaternion (w >= 0) of a rotation matrix (Shepperd in long double).
inline Q quatOfRotation(const M& m) {
  const auto r = [&](int i, int j) { return m[3 * i + j]; };
  const L t = r(0, 0) + r(1, 1) + r(2, 2);
  Q q;
  if (t >= r(0, 0) && t >= r(1, 1) && t >= r(2, 2)) {
    const L s = 2 * std::sqrt(1 + t);
    q = {(r(2, 1) - r(1, 2)) / s, (r(0, 2) - r(2, 0)) / s, (r(1, 0) - r(0, 1)) / s, s / 4};
  } else if (r(0, 0) >= r(1, 1) && r(0, 0) >= r(2, 2)) {
    const L s = 2 * std::sqrt(1 + r(0, 0) - r(1, 1) - r(2, 2));
    q = {s / 4, (r(0, 1) + r(1, 0)) / s, (r(0, 2) + r(2, 0)) / s, (r(2, 1) - r(1, 2)) / s};
  } else if (r(1, 1) >= r(2, 2)) {
    const L s = 2 * std::sqrt(1 + r(1, 1) - r(0, 0) - r(2, 2));
    q = {(r(0, 1) + r(1, 0)) / s, s / 4, (r(1, 2) + r(2, 1)) / s, (r(0, 2) - r(2, 0)) / s};
  } else {
    const L s = 2 * std::sqrt(1 + r(2, 2) - r(0, 0) - r(1, 1));
    q = {(r(0, 2) + r(2, 0)) / s, (r(1, 2) + r(2, 1)) / s, s / 4, (r(1, 0) - r(0, 1)) / s};
  }
  q = unit(q);
  return q.w < 0 ? neg(q) : q;
}

// Nearest rotation of any non-singular matrix with positive determinant, as a quaternion.
inline Q quatOfMatrix(const float* m) {
  M x;
  for (int k = 0; k < 9; ++k) x[k] = m[k];
  return quatOfRotation(polar(x));
}

inline Q fromAxisAngle(L ax, L ay, L az, L angle) {
  const L n = std::sqrt(ax * ax + ay * ay + az * az);
  const L s = std::sin(angle / 2) / n;
  return {ax * s, ay * s, az * s, std::cos(angle / 2)};
}
inline Q fromRotVec(L rx, L ry, L rz) {
  const L a = std::sqrt(rx * rx + ry * ry + rz * rz);
  if (a == 0) return {};
  return fromAxisAngle(rx, ry, rz, a);
}
inline std::array<L, 3> rotVec(const Q& quat) {
  Q q = unit(quat);
  if (q.w < 0) q = neg(q);
  const L s = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z);
  const L f = s == 0 ? 2 / q.w : 2 * std::atan2(s, q.w) / s;
  return {q.x * f, q.y * f, q.z * f};
}
inline Q elementary(int axis, L angle) {
  Q q{0, 0, 0, std::cos(angle / 2)};
  (axis == 0 ? q.x : axis == 1 ? q.y : q.z) = std::sin(angle / 2);
  return q;
}
inline Q fromEuler(const ref::EulerSequence& s, L a, L b, L c) {
  const Q q0 = elementary(s.axes[0], a), q1 = elementary(s.axes[1], b), q2 = elementary(s.axes[2], c);
  return s.intrinsic ? mul(mul(q0, q1), q2) : mul(mul(q2, q1), q0);
}
// The rotation angle of q in [0, pi].
inline L angleOf(const Q& quat) {
  const Q q = unit(quat);
  return 2 * std::atan2(std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z), std::abs(q.w));
}
// v rotated by unit-normalised q.
inline std::array<L, 3> rotate(const Q& q, const std::array<L, 3>& v) {
  const M m = matrix(q);
  return {m[0] * v[0] + m[1] * v[1] + m[2] * v[2], m[3] * v[0] + m[4] * v[1] + m[5] * v[2],
          m[6] * v[0] + m[7] * v[1] + m[8] * v[2]};
}
inline std::array<L, 3> unit3(L x, L y, L z) {
  const L n = std::sqrt(x * x + y * y + z * z);
  return {x / n, y / n, z / n};
}

}  // namespace vkrot::test::oracle
