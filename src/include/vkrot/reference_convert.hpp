// The scalar reference of the batched conversions (vkrot/convert.hpp): the formulas of
// shaders/quat_convert.glsl in C++ templates (float and double), header-only so that the CPU
// fast path's loops inline them. Matrices are row-major arrays r(i, j) = m[3 i + j] (p' = R p).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

#include "vkrot/export.hpp"
#include "vkrot/reference.hpp"

VKROT_API_BEGIN
namespace vkrot::ref {

namespace convert_detail {
template <class T> inline constexpr T kPi = T(3.14159265358979323846264338327950288L);
template <class T> T maxAbs(T x, T y, T z) { return std::max(std::abs(x), std::max(std::abs(y), std::abs(z))); }
// |v| without under/overflow of the squares; 0 for v == 0.
template <class T> T length3(T x, T y, T z) {
  const T m = maxAbs(x, y, z);
  if (!(m > T(0))) return m == T(0) ? T(0) : m;  // NaN stays NaN
  x /= m, y /= m, z /= m;
  return m * std::sqrt(x * x + y * y + z * z);
}
template <class T> Quat<T> normalized(const Quat<T>& q) {
  const T n = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
  return quatFromXyzw(q.x / n, q.y / n, q.z / n, q.w / n);
}
template <class T> Quat<T> negated(const Quat<T>& q) { return quatFromXyzw(-q.x, -q.y, -q.z, -q.w); }
template <class T> Quat<T> hamilton(const Quat<T>& a, const Quat<T>& b) {
  return quatFromXyzw(a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y, a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
                      a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w, a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z);
}
// atan2 in (-pi, pi] (atan2(+-0, x < 0) = pi), from the polynomial atan2NonNegative.
template <class T> T atan2Full(T y, T x) {
  T r = atan2NonNegative(std::abs(y), std::abs(x));
  if (x < T(0)) r = kPi<T> - r;
  return y < T(0) ? -r : r;
}
}  // namespace convert_detail

// Row-major rotation matrix of q/|q| (qc_matrix_from_quat).
template <class T> std::array<T, 9> matrixRowMajor(const Quat<T>& quat) {
  const Quat<T> q = convert_detail::normalized(quat);
  const T x = q.x, y = q.y, z = q.z, w = q.w;
  return {T(1) - T(2) * (y * y + z * z), T(2) * (x * y - w * z), T(2) * (x * z + w * y),
          T(2) * (x * y + w * z), T(1) - T(2) * (x * x + z * z), T(2) * (y * z - w * x),
          T(2) * (x * z - w * y), T(2) * (y * z + w * x), T(1) - T(2) * (x * x + y * y)};
}

// Unit quaternion (w >= 0) of the rotation nearest to a row-major matrix of any uniform positive
// scale (qc_quat_from_matrix): scaled by its largest entry and RMS column length, projected by
// three Newton–Schulz steps X <- X (3 I - X^T X) / 2 onto the orthogonal polar factor (while
// ||X^T X - I|| < 1), then Shepperd's method and a normalisation. A matrix already orthonormal
// to T's precision (every entry of X^T X - I within kOrthonormalEps eps, as rounded rotation
// matrices are) skips the steps: they would move X by at most ||X^T X - I||_2 / 2 <= 6 eps
// (7e-7), inside the bound with the rest of the error (3e-7 measured; the measured maxima against
// the oracle did not grow). The GLSL function always projects.
inline constexpr int kOrthonormalEps = 4;
template <class T> Quat<T> quatFromMatrixProjected(const T* m) {
  using convert_detail::maxAbs;
  T x[3][3];  // x[row][col]
  T big = T(0);
  for (int r = 0; r < 3; ++r) big = std::max(big, maxAbs(m[3 * r], m[3 * r + 1], m[3 * r + 2]));
  T sum = T(0);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      x[r][c] = m[3 * r + c] * (T(1) / big);
      sum += x[r][c] * x[r][c];
    }
  const T inv = T(1) / std::sqrt(sum / T(3));
  for (auto& row : x)
    for (T& e : row) e *= inv;
  bool orthonormal = true;  // |(X^T X)(r, c) - I(r, c)| <= 4 eps (NaN: false)
  for (int r = 0; r < 3; ++r)
    for (int c = r; c < 3; ++c) {
      const T p = x[0][r] * x[0][c] + x[1][r] * x[1][c] + x[2][r] * x[2][c];
      orthonormal = orthonormal && std::abs(p - (r == c ? T(1) : T(0))) <=
                                       T(kOrthonormalEps) * std::numeric_limits<T>::epsilon();
    }
  for (int step = 0; step < (orthonormal ? 0 : 3); ++step) {
    T g[3][3];  // 1.5 I - 0.5 X^T X
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) {
        const T p = x[0][r] * x[0][c] + x[1][r] * x[1][c] + x[2][r] * x[2][c];
        g[r][c] = (r == c ? T(1.5) : T(0)) - T(0.5) * p;
      }
    T y[3][3];
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) y[r][c] = x[r][0] * g[0][c] + x[r][1] * g[1][c] + x[r][2] * g[2][c];
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) x[r][c] = y[r][c];
  }
  const T t = x[0][0] + x[1][1] + x[2][2];
  Quat<T> q;
  if (t >= x[0][0] && t >= x[1][1] && t >= x[2][2]) {
    const T s = T(2) * std::sqrt(T(1) + t);
    q = quatFromXyzw((x[2][1] - x[1][2]) / s, (x[0][2] - x[2][0]) / s, (x[1][0] - x[0][1]) / s, T(0.25) * s);
  } else if (x[0][0] >= x[1][1] && x[0][0] >= x[2][2]) {
    const T s = T(2) * std::sqrt(T(1) + x[0][0] - x[1][1] - x[2][2]);
    q = quatFromXyzw(T(0.25) * s, (x[0][1] + x[1][0]) / s, (x[0][2] + x[2][0]) / s, (x[2][1] - x[1][2]) / s);
  } else if (x[1][1] >= x[2][2]) {
    const T s = T(2) * std::sqrt(T(1) + x[1][1] - x[0][0] - x[2][2]);
    q = quatFromXyzw((x[0][1] + x[1][0]) / s, T(0.25) * s, (x[1][2] + x[2][1]) / s, (x[0][2] - x[2][0]) / s);
  } else {
    const T s = T(2) * std::sqrt(T(1) + x[2][2] - x[0][0] - x[1][1]);
    q = quatFromXyzw((x[0][2] + x[2][0]) / s, (x[1][2] + x[2][1]) / s, T(0.25) * s, (x[1][0] - x[0][1]) / s);
  }
  if (q.w < T(0)) q = convert_detail::negated(q);
  return convert_detail::normalized(q);
}

// Rotation vector of q/|q| (w >= 0 taken): 2 atan2(|v|, w) v/|v|, factor 2/w at |v| = 0.
template <class T> Vec3<T> rotVecFromQuat(const Quat<T>& quat) {
  Quat<T> q = convert_detail::normalized(quat);
  if (q.w < T(0)) q = convert_detail::negated(q);
  const T s = convert_detail::length3(q.x, q.y, q.z);
  const T f = s > T(0) ? T(2) * atan2NonNegative(s, q.w) / s : T(2) / q.w;
  return Vec3<T>(q.x * f, q.y * f, q.z * f);
}

// Unit quaternion of a rotation vector: (r sinc(|r|/2)/2, cos(|r|/2)), renormalised.
template <class T> Quat<T> quatFromRotVec(const Vec3<T>& r) {
  const T h = T(0.5) * convert_detail::length3(r.x, r.y, r.z);
  const T f = T(0.5) * sinc(h);
  return convert_detail::normalized(quatFromXyzw(r.x * f, r.y * f, r.z * f, std::cos(h)));
}

// Axis (unit; (1, 0, 0) for the identity) and angle in [0, pi] of q/|q|, w >= 0 taken.
template <class T> std::array<T, 4> axisAngleFromQuat(const Quat<T>& quat) {
  Quat<T> q = convert_detail::normalized(quat);
  if (q.w < T(0)) q = convert_detail::negated(q);
  const T s = convert_detail::length3(q.x, q.y, q.z);
  if (s == T(0)) return {T(1), T(0), T(0), T(0)};
  return {q.x / s, q.y / s, q.z / s, T(2) * atan2NonNegative(s, q.w)};
}

// Unit quaternion of `angle` about axis/|axis| (ref::fromAxisAngle, renormalised).
template <class T> Quat<T> quatFromAxisAngle(const Vec3<T>& axis, T angle) {
  return convert_detail::normalized(fromAxisAngle(axis, angle));
}

// Quaternion of Euler angles (ref::fromEuler, renormalised).
template <class T> Quat<T> quatFromEuler(const EulerSequence& seq, const Vec3<T>& e) {
  return convert_detail::normalized(fromEuler(seq, e));
}

// Euler angles of q/|q| (qc_euler_from_quat: ref::toEuler's formulas with the polynomial atan2)
// and whether the element is at gimbal lock (middle angle within eps of a limit: third angle 0).
template <class T> Vec3<T> eulerFromQuat(const EulerSequence& seq, const Quat<T>& q, bool& locked) {
  using convert_detail::atan2Full;
  using convert_detail::kPi;
  const Quat<T> n = convert_detail::normalized(q);
  const T v[3] = {n.x, n.y, n.z};
  const bool proper = seq.axes[0] == seq.axes[2];
  const int i = seq.intrinsic ? seq.axes[2] : seq.axes[0];
  const int j = seq.axes[1];
  const int k = proper ? 3 - i - j : (seq.intrinsic ? seq.axes[0] : seq.axes[2]);
  const T sign = T((i - j) * (j - k) * (k - i) / 2);
  T a, b, c, d;
  if (proper) {
    a = n.w, b = v[i], c = v[j], d = sign * v[k];
  } else {
    a = n.w - v[j], b = v[i] + sign * v[k], c = v[j] + n.w, d = sign * v[k] - v[i];
  }
  const T hab = std::sqrt(a * a + b * b);
  const T hcd = std::sqrt(c * c + d * d);
  const T halfSum = atan2Full(b, a);
  const T halfDiff = atan2Full(d, c);
  constexpr T kEps = std::numeric_limits<T>::epsilon();
  T middle, first, last;
  locked = true;
  if (hcd <= kEps * hab) {
    middle = T(0);
    first = seq.intrinsic ? T(0) : T(2) * halfSum;
    last = seq.intrinsic ? T(2) * halfSum : T(0);
  } else if (hab <= kEps * hcd) {
    middle = kPi<T>;
    first = seq.intrinsic ? T(0) : T(-2) * halfDiff;
    last = seq.intrinsic ? T(2) * halfDiff : T(0);
  } else {
    locked = false;
    middle = T(2) * atan2NonNegative(hcd, hab);
    first = halfSum - halfDiff;
    last = halfSum + halfDiff;
  }
  if (!proper) {
    last *= sign;
    middle -= kPi<T> / T(2);
  }
  const auto wrap = [](T x) { return x > kPi<T> ? x - T(2) * kPi<T> : (x <= -kPi<T> ? x + T(2) * kPi<T> : x); };
  first = wrap(first);
  last = wrap(last);
  return seq.intrinsic ? Vec3<T>(last, middle, first) : Vec3<T>(first, middle, last);
}

// Angle in [0, pi] of the rotation between a/|a| and b/|b|: 4 atan2(|a - b|, |a + b|), b flipped
// to dot(a, b) >= 0.
template <class T> T angleBetween(const Quat<T>& qa, const Quat<T>& qb) {
  const Quat<T> a = convert_detail::normalized(qa);
  Quat<T> b = convert_detail::normalized(qb);
  if (a.x * b.x + a.y * b.y + a.z * b.z + a.w * b.w < T(0)) b = convert_detail::negated(b);
  const T dx = a.x - b.x, dy = a.y - b.y, dz = a.z - b.z, dw = a.w - b.w;
  const T sx = a.x + b.x, sy = a.y + b.y, sz = a.z + b.z, sw = a.w + b.w;
  return T(4) * atan2NonNegative(std::sqrt(dx * dx + dy * dy + dz * dz + dw * dw),
                                 std::sqrt(sx * sx + sy * sy + sz * sz + sw * sw));
}

}  // namespace vkrot::ref

VKROT_API_END
