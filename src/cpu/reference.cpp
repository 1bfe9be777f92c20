// The scalar CPU reference: each function mirrors its namesake in shaders/quat.glsl expression by
// expression (same operations, same order), so that a GPU/CPU difference points at a bug. Built
// with -ffp-contract=off (src/cpu/CMakeLists.txt).
#include "vkrot/reference.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numbers>
#include <type_traits>

namespace vkrot::ref {

static_assert(offsetof(Quat<float>, x) == 0 && offsetof(Quat<float>, w) == 3 * sizeof(float),
              "vkrot stores quaternions x, y, z, w (glm's default; GLM_FORCE_QUAT_DATA_WXYZ breaks it)");
static_assert(offsetof(Quat<double>, x) == 0 && offsetof(Quat<double>, w) == 3 * sizeof(double));
static_assert(sizeof(Quat<float>) == 4 * sizeof(float) && sizeof(Vec3<float>) == 3 * sizeof(float));

namespace {

// quat_safe_scale's range for a squared norm; the same for double (there it rarely triggers).
template <class T> constexpr T kMinSquare = T(1e-30);
template <class T> constexpr T kMaxSquare = T(1e30);
template <class T> constexpr T kPi = std::numbers::pi_v<T>;

template <class T> T quietNan() { return std::numeric_limits<T>::quiet_NaN(); }
template <class T> Quat<T> nanQuat() {
  return quatFromXyzw(quietNan<T>(), quietNan<T>(), quietNan<T>(), quietNan<T>());
}
template <class T> Vec3<T> nanVec3() { return Vec3<T>(quietNan<T>()); }

// GLSL dot and cross, summed left to right as written in the GLSL spec.
template <class T> T dot4(const Quat<T>& a, const Quat<T>& b) {
  return a.x * b.x + a.y * b.y + a.z * b.z + a.w * b.w;
}
template <class T> T dot3(const Vec3<T>& a, const Vec3<T>& b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
template <class T> Vec3<T> cross3(const Vec3<T>& a, const Vec3<T>& b) {
  return Vec3<T>(a.y * b.z - b.y * a.z, a.z * b.x - b.z * a.x, a.x * b.y - b.x * a.y);
}
template <class T> Vec3<T> scaled(const Vec3<T>& v, T f) { return Vec3<T>(v.x * f, v.y * f, v.z * f); }
template <class T> Vec3<T> add3(const Vec3<T>& a, const Vec3<T>& b) {
  return Vec3<T>(a.x + b.x, a.y + b.y, a.z + b.z);
}
template <class T> Vec3<T> vectorPart(const Quat<T>& q) { return Vec3<T>(q.x, q.y, q.z); }
template <class T> Quat<T> scaled(const Quat<T>& q, T f) {
  return quatFromXyzw(q.x * f, q.y * f, q.z * f, q.w * f);
}

// quat_safe_scale: how to scale a vector before it is squared. No scaling while the squared norm
// n2 is in [1e-30, 1e30]. Otherwise divide by the largest |component| m: float multiplies by 1/m
// as the shader does (a subnormal m then gives NaN, as a device that flushes subnormals does);
// double multiplies by the power of two 2^-ilogb(m), which is exact for every finite input,
// subnormals included (1/m of a subnormal m would overflow). A zero or non-finite m scales every
// component to NaN, so that whatever the caller computes from it is NaN.
// The scaled component c is scalbn(c * factor, exponent).
template <class T> struct Scale {
  T factor = T(1);
  int exponent = 0;
};
template <class T> Scale<T> safeScale(T n2, T x, T y, T z, T w) {
  if (n2 >= kMinSquare<T> && n2 <= kMaxSquare<T>) return {};
  const T m = std::max(std::max(std::abs(x), std::abs(y)), std::max(std::abs(z), std::abs(w)));
  if constexpr (std::is_same_v<T, float>) {
    return {T(1) / m, 0};
  } else {
    if (!(m > T(0)) || std::isinf(m)) return {quietNan<T>(), 0};
    return {T(1), -std::ilogb(m)};
  }
}
template <class T> Scale<T> safeScale(const Quat<T>& q) { return safeScale(dot4(q, q), q.x, q.y, q.z, q.w); }
template <class T> Scale<T> safeScale(const Vec3<T>& v) { return safeScale(dot3(v, v), v.x, v.y, v.z, T(0)); }
template <class T> T apply(T c, const Scale<T>& s) {
  if constexpr (std::is_same_v<T, float>) {
    return c * s.factor;
  } else {
    return s.exponent == 0 ? c * s.factor : std::scalbn(c * s.factor, s.exponent);
  }
}
template <class T> Quat<T> scaled(const Quat<T>& q, const Scale<T>& s) {
  return quatFromXyzw(apply(q.x, s), apply(q.y, s), apply(q.z, s), apply(q.w, s));
}
template <class T> Vec3<T> scaled(const Vec3<T>& v, const Scale<T>& s) {
  return Vec3<T>(apply(v.x, s), apply(v.y, s), apply(v.z, s));
}
// v and q scaled by safeScale: every component at most 1 in magnitude when scaling was needed.
template <class T> Vec3<T> prescaled(const Vec3<T>& v) { return scaled(v, safeScale(v)); }
template <class T> Quat<T> prescaled(const Quat<T>& q) { return scaled(q, safeScale(q)); }

// v/|v| with the same scaling rule; zero or non-finite v -> NaN.
template <class T> Vec3<T> normalize3(const Vec3<T>& v) {
  const Vec3<T> a = prescaled(v);
  const T n = std::sqrt(dot3(a, a));
  return Vec3<T>(a.x / n, a.y / n, a.z / n);
}

// |v| of 3 or 4 components without overflow or underflow; 0 for zero, Inf/NaN propagate.
template <class T> T lengthSafe(T n2, T x, T y, T z, T w) {
  if (n2 >= kMinSquare<T> && n2 <= kMaxSquare<T>) return std::sqrt(n2);
  if (std::isnan(n2)) return n2;
  const T m = std::max(std::max(std::abs(x), std::abs(y)), std::max(std::abs(z), std::abs(w)));
  if (m == T(0) || std::isinf(m)) return m;
  if constexpr (std::is_same_v<T, float>) {
    const T f = T(1) / m;
    const T sx = x * f, sy = y * f, sz = z * f, sw = w * f;
    return m * std::sqrt(sx * sx + sy * sy + sz * sz + sw * sw);
  } else {
    const int e = std::ilogb(m);  // exact power-of-two scaling, subnormals included
    const T sx = std::scalbn(x, -e), sy = std::scalbn(y, -e), sz = std::scalbn(z, -e),
            sw = std::scalbn(w, -e);
    return std::scalbn(std::sqrt(sx * sx + sy * sy + sz * sz + sw * sw), e);
  }
}
template <class T> T length3(const Vec3<T>& v) { return lengthSafe(dot3(v, v), v.x, v.y, v.z, T(0)); }

template <class T> Quat<T> elementary(int axis, T angle) {
  T v[3] = {T(0), T(0), T(0)};
  v[axis] = std::sin(T(0.5) * angle);
  return quatFromXyzw(v[0], v[1], v[2], std::cos(T(0.5) * angle));
}

// Wraps an angle of (-3 pi, 3 pi) into (-pi, pi].
template <class T> T wrapAngle(T a) {
  if (a > kPi<T>) return a - T(2) * kPi<T>;
  if (a <= -kPi<T>) return a + T(2) * kPi<T>;
  return a;
}

// quat_atan_core / quat_atan01: float only, the GLSL literals as float.
float atanCore(float z) {
  const float z2 = z * z;
  const float p = ((8.05374449538e-2f * z2 - 1.38776856032e-1f) * z2 + 1.99777106478e-1f) * z2
                  - 3.33329491539e-1f;
  return z + z * z2 * p;
}
float atan01(float z) {
  return z > 0.41421356237f ? std::numbers::pi_v<float> / 4.0f + atanCore((z - 1.0f) / (z + 1.0f))
                            : atanCore(z);
}

}  // namespace

template <class T> Quat<T> quatFromWxyz(T w, T x, T y, T z) { return Quat<T>(w, x, y, z); }
template <class T> Quat<T> quatFromXyzw(T x, T y, T z, T w) { return Quat<T>(w, x, y, z); }

template <class T> Quat<T> multiply(const Quat<T>& a, const Quat<T>& b) {
  const Vec3<T> c = cross3(vectorPart(a), vectorPart(b));
  return quatFromXyzw(a.w * b.x + b.w * a.x + c.x, a.w * b.y + b.w * a.y + c.y,
                      a.w * b.z + b.w * a.z + c.z, a.w * b.w - dot3(vectorPart(a), vectorPart(b)));
}

template <class T> Quat<T> conjugate(const Quat<T>& q) { return quatFromXyzw(-q.x, -q.y, -q.z, q.w); }

template <class T> Quat<T> inverse(const Quat<T>& q) {
  const Scale<T> f = safeScale(q);
  const Quat<T> s = scaled(q, f);
  return scaled(conjugate(s), Scale<T>{f.factor / dot4(s, s), f.exponent});
}

template <class T> T norm(const Quat<T>& q) { return lengthSafe(dot4(q, q), q.x, q.y, q.z, q.w); }

template <class T> Quat<T> normalize(const Quat<T>& q) {
  const Quat<T> s = prescaled(q);
  const T n = std::sqrt(dot4(s, s));
  return quatFromXyzw(s.x / n, s.y / n, s.z / n, s.w / n);
}

template <class T> T safeLength(const Vec3<T>& v) { return length3(v); }
template <class T> T safeLength(const Quat<T>& q) { return norm(q); }
template <class T> Vec3<T> normalizeScaled(const Vec3<T>& v) { return normalize3(v); }
template <class T> Quat<T> normalizeScaled(const Quat<T>& q) { return normalize(q); }

template <class T> Quat<T> fromAxisAngle(const Vec3<T>& axis, T angle) {
  if (axis == Vec3<T>(T(0))) return angle == T(0) ? quatFromXyzw(T(0), T(0), T(0), T(1)) : nanQuat<T>();
  const Vec3<T> a = prescaled(axis);
  const Vec3<T> v = scaled(a, std::sin(T(0.5) * angle) / std::sqrt(dot3(a, a)));
  return quatFromXyzw(v.x, v.y, v.z, std::cos(T(0.5) * angle));
}

template <class T> AxisAngle<T> toAxisAngle(const Quat<T>& q) {
  const Quat<T> n = normalize(q);
  const Vec3<T> v = vectorPart(n);
  const T vlen = length3(v);
  if (vlen == T(0)) return {Vec3<T>(T(1), T(0), T(0)), T(0)};
  const Vec3<T> axis = normalize3(v);
  return {n.w < T(0) ? -axis : axis, T(2) * atan2NonNegative(vlen, std::abs(n.w))};
}

template <class T> Mat3<T> toMatrix(const Quat<T>& q) {
  const Quat<T> s = prescaled(q);
  const T k = T(2) / dot4(s, s);
  const T xx = s.x * s.x, yy = s.y * s.y, zz = s.z * s.z;
  const T xy = s.x * s.y, xz = s.x * s.z, yz = s.y * s.z;
  const T wx = s.w * s.x, wy = s.w * s.y, wz = s.w * s.z;
  Mat3<T> m;  // m[column][row]
  m[0] = Vec3<T>(T(1) - k * (yy + zz), k * (xy + wz), k * (xz - wy));
  m[1] = Vec3<T>(k * (xy - wz), T(1) - k * (xx + zz), k * (yz + wx));
  m[2] = Vec3<T>(k * (xz + wy), k * (yz - wx), T(1) - k * (xx + yy));
  return m;
}

namespace {

// m divided by its RMS column length sqrt(sum m_ij^2 / 3), computed after an exact power-of-two
// scaling by the largest |element| (so neither 1e300 nor subnormal elements overflow or
// underflow); m itself when that length is within 4 eps of 1, or zero or not finite.
template <class T> Mat3<T> unitScale(const Mat3<T>& m) {
  T big = T(0);
  for (int c = 0; c < 3; ++c) {
    for (int r = 0; r < 3; ++r) big = std::max(big, std::abs(m[c][r]));
  }
  if (!(big > T(0)) || !std::isfinite(big)) return m;
  const int e = std::ilogb(big);
  Mat3<T> s;
  T sum = T(0);
  for (int c = 0; c < 3; ++c) {
    for (int r = 0; r < 3; ++r) {
      s[c][r] = std::scalbn(m[c][r], -e);
      sum += s[c][r] * s[c][r];
    }
  }
  const T rms = std::sqrt(sum / T(3));
  if (std::abs(std::scalbn(rms, e) - T(1)) <= T(4) * std::numeric_limits<T>::epsilon()) return m;
  for (int c = 0; c < 3; ++c) {
    for (int r = 0; r < 3; ++r) s[c][r] /= rms;
  }
  return s;
}

}  // namespace

// S. W. Shepperd, "Quaternion from rotation matrix", J. Guidance and Control 1(3), 1978.
template <class T> Quat<T> fromMatrix(const Mat3<T>& input) {
  const Mat3<T> m = unitScale(input);
  const auto r = [&m](int row, int col) { return m[col][row]; };
  const T trace = r(0, 0) + r(1, 1) + r(2, 2);
  Quat<T> q;
  if (trace >= r(0, 0) && trace >= r(1, 1) && trace >= r(2, 2)) {
    const T s = T(2) * std::sqrt(T(1) + trace);  // 4|w|
    q = quatFromXyzw((r(2, 1) - r(1, 2)) / s, (r(0, 2) - r(2, 0)) / s, (r(1, 0) - r(0, 1)) / s,
                     T(0.25) * s);
  } else if (r(0, 0) >= r(1, 1) && r(0, 0) >= r(2, 2)) {
    const T s = T(2) * std::sqrt(T(1) + r(0, 0) - r(1, 1) - r(2, 2));  // 4|x|
    q = quatFromXyzw(T(0.25) * s, (r(0, 1) + r(1, 0)) / s, (r(0, 2) + r(2, 0)) / s,
                     (r(2, 1) - r(1, 2)) / s);
  } else if (r(1, 1) >= r(2, 2)) {
    const T s = T(2) * std::sqrt(T(1) + r(1, 1) - r(0, 0) - r(2, 2));  // 4|y|
    q = quatFromXyzw((r(0, 1) + r(1, 0)) / s, T(0.25) * s, (r(1, 2) + r(2, 1)) / s,
                     (r(0, 2) - r(2, 0)) / s);
  } else {
    const T s = T(2) * std::sqrt(T(1) + r(2, 2) - r(0, 0) - r(1, 1));  // 4|z|
    q = quatFromXyzw((r(0, 2) + r(2, 0)) / s, (r(1, 2) + r(2, 1)) / s, T(0.25) * s,
                     (r(1, 0) - r(0, 1)) / s);
  }
  if (q.w < T(0)) q = scaled(q, T(-1));
  return normalize(q);
}

bool parseEulerSequence(std::string_view axes, bool intrinsic, EulerSequence& out) {
  if (axes.size() != 3) return false;
  std::array<int, 3> parsed{};
  for (std::size_t i = 0; i < 3; ++i) {
    if (axes[i] < 'x' || axes[i] > 'z') return false;
    parsed[i] = axes[i] - 'x';
  }
  if (parsed[0] == parsed[1] || parsed[1] == parsed[2]) return false;
  out.axes = parsed;
  out.intrinsic = intrinsic;
  return true;
}

std::string toString(const EulerSequence& seq) {
  std::string s;
  for (int a : seq.axes) s += static_cast<char>('x' + a);
  return s + (seq.intrinsic ? " (intrinsic)" : " (extrinsic)");
}

template <class T> Quat<T> fromEuler(const EulerSequence& seq, const Vec3<T>& angles) {
  const Quat<T> q0 = elementary(seq.axes[0], angles[0]);
  const Quat<T> q1 = elementary(seq.axes[1], angles[1]);
  const Quat<T> q2 = elementary(seq.axes[2], angles[2]);
  return seq.intrinsic ? multiply(multiply(q0, q1), q2) : multiply(multiply(q2, q1), q0);
}

// E. Bernardes, S. Viollet, "Quaternion to Euler angles conversion: A direct, general and
// computationally efficient method", PLoS ONE 17(11), 2022 (also SciPy's Rotation.as_euler).
// Works on the extrinsic form; an intrinsic sequence is the reversed extrinsic one.
template <class T> Vec3<T> toEuler(const EulerSequence& seq, const Quat<T>& q) {
  const Quat<T> n = normalize(q);
  const T v[3] = {n.x, n.y, n.z};
  const bool proper = seq.axes[0] == seq.axes[2];
  const int i = seq.intrinsic ? seq.axes[2] : seq.axes[0];
  const int j = seq.axes[1];
  const int k = proper ? 3 - i - j : (seq.intrinsic ? seq.axes[0] : seq.axes[2]);
  const T sign = T((i - j) * (j - k) * (k - i) / 2);  // +1 for an even permutation of (x, y, z)
  T a, b, c, d;
  if (proper) {
    a = n.w;
    b = v[i];
    c = v[j];
    d = sign * v[k];
  } else {  // rotated into a proper-Euler form whose middle angle is pi/2 more
    a = n.w - v[j];
    b = v[i] + sign * v[k];
    c = v[j] + n.w;
    d = sign * v[k] - v[i];
  }
  const T hab = std::hypot(a, b);
  const T hcd = std::hypot(c, d);
  const T halfSum = std::atan2(b, a);
  const T halfDiff = std::atan2(d, c);
  // Gimbal lock when the middle angle is within 2 eps of its limit: the term dropped then moves
  // the rotation by at most 2 eps rad. Extrinsic angles: `first` about axis i, `last` about axis k
  // (times sign for Tait-Bryan); at lock the caller's third angle is the one set to 0.
  constexpr T kEps = std::numeric_limits<T>::epsilon();
  T middle, first, last;
  if (hcd <= kEps * hab) {  // middle at 0: only first + last is defined
    middle = T(0);
    first = seq.intrinsic ? T(0) : T(2) * halfSum;
    last = seq.intrinsic ? T(2) * halfSum : T(0);
  } else if (hab <= kEps * hcd) {  // middle at pi: only last - first is defined
    middle = kPi<T>;
    first = seq.intrinsic ? T(0) : T(-2) * halfDiff;
    last = seq.intrinsic ? T(2) * halfDiff : T(0);
  } else {
    middle = T(2) * std::atan2(hcd, hab);
    first = halfSum - halfDiff;
    last = halfSum + halfDiff;
  }
  const T mid = proper ? middle : middle - kPi<T> / T(2);
  if (!proper) last = sign * last;
  first = wrapAngle(first);
  last = wrapAngle(last);
  return seq.intrinsic ? Vec3<T>(last, mid, first) : Vec3<T>(first, mid, last);
}

// For unit u, v at angle A: the half-angle quaternion (n |u - v|, |u + v|) / 2 = (n sin(A/2),
// cos(A/2)), normalised, with n the unit axis of u x v taken from the well-conditioned one of
// u x (u + v) (near opposite vectors) and (u - v) x u (near parallel ones).
template <class T> Quat<T> rotationBetween(const Vec3<T>& from, const Vec3<T>& to) {
  const Vec3<T> u = normalize3(from);
  const Vec3<T> v = normalize3(to);
  const Vec3<T> h = add3(u, v);
  const Vec3<T> d = add3(u, -v);
  const T hlen = length3(h);
  const T dlen = length3(d);
  Vec3<T> axis = dlen < hlen ? cross3(d, u) : cross3(u, h);
  if (axis == Vec3<T>(T(0))) {
    if (hlen >= dlen) return quatFromXyzw(T(0), T(0), T(0), T(1));
    // Opposite: any axis perpendicular to u; cross with the basis vector least aligned with u.
    const Vec3<T> au(std::abs(u.x), std::abs(u.y), std::abs(u.z));
    Vec3<T> e(T(0));
    e[au.x <= au.y && au.x <= au.z ? 0 : (au.y <= au.z ? 1 : 2)] = T(1);
    axis = cross3(u, e);
  }
  const Vec3<T> n = scaled(normalize3(axis), dlen);
  return normalize(quatFromXyzw(n.x, n.y, n.z, hlen));
}

template <class T> Vec3<T> rotateUnit(const Quat<T>& q, const Vec3<T>& p) {
  const Vec3<T> t = scaled(cross3(vectorPart(q), p), T(2));  // 2 * cross: the same products
  return add3(add3(p, scaled(t, q.w)), cross3(vectorPart(q), t));
}

template <class T> Vec3<T> rotate(const Quat<T>& q, const Vec3<T>& p) {
  const Quat<T> s = prescaled(q);
  const Vec3<T> t = scaled(cross3(vectorPart(s), p), T(2) / dot4(s, s));
  return add3(add3(p, scaled(t, s.w)), cross3(vectorPart(s), t));
}

template <class T> Vec3<T> rodriguesRotate(const Vec3<T>& k, T c, T s, T omc, const Vec3<T>& p) {
  return add3(add3(scaled(p, c), scaled(cross3(k, p), s)), scaled(k, dot3(k, p) * omc));
}

template <class T> Vec3<T> rodriguesRotate(const Vec3<T>& axis, T angle, const Vec3<T>& p) {
  if (axis == Vec3<T>(T(0))) return angle == T(0) ? p : nanVec3<T>();
  const Vec3<T> a = prescaled(axis);
  const T n = std::sqrt(dot3(a, a));
  const Vec3<T> k(a.x / n, a.y / n, a.z / n);
  const T h = std::sin(T(0.5) * angle);
  return rodriguesRotate(k, std::cos(angle), std::sin(angle), T(2) * h * h, p);
}

template <class T> Quat<T> slerp(const Quat<T>& q0, const Quat<T>& q1, T t, SlerpPath path) {
  return slerpOnArc(slerpArc(q0, q1, path), t);
}

template <class T> SlerpArc<T> slerpArc(const Quat<T>& q0, const Quat<T>& q1, SlerpPath path) {
  const Quat<T> a = normalize(q0);
  Quat<T> b = normalize(q1);
  if (path == SlerpPath::Shortest && dot4(a, b) < T(0)) b = scaled(b, T(-1));
  const Quat<T> diff = quatFromXyzw(b.x - a.x, b.y - a.y, b.z - a.z, b.w - a.w);
  const Quat<T> sum = quatFromXyzw(b.x + a.x, b.y + a.y, b.z + a.z, b.w + a.w);
  const T omega = T(2) * atan2NonNegative(std::sqrt(dot4(diff, diff)), std::sqrt(dot4(sum, sum)));
  return {a, b, omega, sinc(omega)};
}

template <class T> Quat<T> slerpOnArc(const SlerpArc<T>& arc, T t) {
  const T u = T(1) - t;
  const T w0 = u * sinc(u * arc.omega) / arc.sincOmega;
  const T w1 = t * sinc(t * arc.omega) / arc.sincOmega;
  const Quat<T>& a = arc.a;
  const Quat<T>& b = arc.b;
  return normalize(quatFromXyzw(w0 * a.x + w1 * b.x, w0 * a.y + w1 * b.y, w0 * a.z + w1 * b.z,
                                w0 * a.w + w1 * b.w));
}

template <class T> Vec3<T> transformRigid(const Quat<T>& unit, const Vec3<T>& t, const Vec3<T>& p) {
  return add3(rotateUnit(unit, p), t);
}

template <class T> Vec3<T> deskewRotate(const SlerpArc<T>& arc, T tau, const Vec3<T>& p) {
  return rotateUnit(slerpOnArc(arc, tau), p);
}

template <class T> Vec3<T> deskewPoint(const SlerpArc<T>& arc, const Vec3<T>& t0, const Vec3<T>& dt,
                                       T tau, const Vec3<T>& p) {
  return add3(deskewRotate(arc, tau, p), add3(t0, scaled(dt, tau)));
}

template <class T> Quat<T> nlerp(const Quat<T>& q0, const Quat<T>& q1, T t, SlerpPath path) {
  const Quat<T> b = path == SlerpPath::Shortest && dot4(q0, q1) < T(0) ? scaled(q1, T(-1)) : q1;
  const T u = T(1) - t;
  return normalize(quatFromXyzw(u * q0.x + t * b.x, u * q0.y + t * b.y, u * q0.z + t * b.z,
                                u * q0.w + t * b.w));
}

template <class T> T atan2NonNegative(T y, T x) {
  if constexpr (std::is_same_v<T, float>) {
    if (y <= x) return x == 0.0f ? 0.0f : atan01(y / x);
    return std::numbers::pi_v<float> / 2.0f - atan01(x / y);
  } else {
    return std::atan2(y, x);
  }
}

template <class T> T sinc(T x) {
  // float: quat_sinc (truncation < 5e-11 below 0.25); double: the same series below 1e-2, where
  // its truncation is < 3e-22.
  constexpr T kSeriesBelow = std::is_same_v<T, float> ? T(0.25) : T(1e-2);
  if (std::abs(x) < kSeriesBelow) {
    const T x2 = x * x;
    return T(1) - x2 * (T(1) / T(6)) * (T(1) - x2 * (T(1) / T(20)) * (T(1) - x2 * (T(1) / T(42))));
  }
  return std::sin(x) / x;
}

#define VKROT_INSTANTIATE(T)                                                                     \
  template Quat<T> quatFromWxyz<T>(T, T, T, T);                                                 \
  template Quat<T> quatFromXyzw<T>(T, T, T, T);                                                 \
  template Quat<T> multiply<T>(const Quat<T>&, const Quat<T>&);                                 \
  template Quat<T> conjugate<T>(const Quat<T>&);                                                \
  template Quat<T> inverse<T>(const Quat<T>&);                                                  \
  template T norm<T>(const Quat<T>&);                                                           \
  template Quat<T> normalize<T>(const Quat<T>&);                                                \
  template T safeLength<T>(const Vec3<T>&);                                                     \
  template T safeLength<T>(const Quat<T>&);                                                     \
  template Vec3<T> normalizeScaled<T>(const Vec3<T>&);                                          \
  template Quat<T> normalizeScaled<T>(const Quat<T>&);                                          \
  template Quat<T> fromAxisAngle<T>(const Vec3<T>&, T);                                         \
  template AxisAngle<T> toAxisAngle<T>(const Quat<T>&);                                         \
  template Mat3<T> toMatrix<T>(const Quat<T>&);                                                 \
  template Quat<T> fromMatrix<T>(const Mat3<T>&);                                               \
  template Quat<T> fromEuler<T>(const EulerSequence&, const Vec3<T>&);                          \
  template Vec3<T> toEuler<T>(const EulerSequence&, const Quat<T>&);                            \
  template Quat<T> rotationBetween<T>(const Vec3<T>&, const Vec3<T>&);                          \
  template Vec3<T> rotateUnit<T>(const Quat<T>&, const Vec3<T>&);                               \
  template Vec3<T> rotate<T>(const Quat<T>&, const Vec3<T>&);                                   \
  template Vec3<T> rodriguesRotate<T>(const Vec3<T>&, T, T, T, const Vec3<T>&);                 \
  template Vec3<T> rodriguesRotate<T>(const Vec3<T>&, T, const Vec3<T>&);                       \
  template Quat<T> slerp<T>(const Quat<T>&, const Quat<T>&, T, SlerpPath);                      \
  template SlerpArc<T> slerpArc<T>(const Quat<T>&, const Quat<T>&, SlerpPath);                  \
  template Quat<T> slerpOnArc<T>(const SlerpArc<T>&, T);                                        \
  template Quat<T> nlerp<T>(const Quat<T>&, const Quat<T>&, T, SlerpPath);                      \
  template Vec3<T> transformRigid<T>(const Quat<T>&, const Vec3<T>&, const Vec3<T>&);           \
  template Vec3<T> deskewRotate<T>(const SlerpArc<T>&, T, const Vec3<T>&);                      \
  template Vec3<T> deskewPoint<T>(const SlerpArc<T>&, const Vec3<T>&, const Vec3<T>&, T,        \
                                  const Vec3<T>&);                                              \
  template T atan2NonNegative<T>(T, T);                                                         \
  template T sinc<T>(T);

VKROT_INSTANTIATE(float)
VKROT_INSTANTIATE(double)
#undef VKROT_INSTANTIATE

}  // namespace vkrot::ref
