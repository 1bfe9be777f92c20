// The scalar reference of the cubic rotation spline and squad (vkrot/reference_spline.hpp): the
// host-side solve and tables in double, and the float formulas of shaders/quat_spline.glsl.
#include "vkrot/reference_spline.hpp"

#include "pose_table.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace vkrot::ref {
namespace {

using glm::dmat3;
using glm::dquat;
using glm::dvec3;

constexpr double factorial(int n) { return n <= 1 ? 1.0 : n * factorial(n - 1); }

// The series in x = theta^2 of the spline's coefficient functions (used below theta = 2, where
// the closed forms cancel; 9 terms: truncation < 1e-14 relative at theta = 2):
//   k2  = (theta - sin theta) / theta^3                       = sum (-1)^m x^m / (2m+3)!
//   k1n = (2 (1 - cos theta) - theta sin theta) / theta^4      = sum (-1)^m (2m+2) x^m / (2m+4)!
//   k2n = (-2 theta + 3 sin theta - theta cos theta) / theta^5 = sum (-1)^(m+1) (2m+2) x^m / (2m+5)!
constexpr int kTerms = 9;
template <class T>
T seriesK2(T x) {
  T r = 0;
  for (int m = kTerms - 1; m >= 0; --m) r = r * x + T((m % 2 ? -1.0 : 1.0) / factorial(2 * m + 3));
  return r;
}
template <class T>
T seriesK1n(T x) {
  T r = 0;
  for (int m = kTerms - 1; m >= 0; --m) r = r * x + T((m % 2 ? -1.0 : 1.0) * (2 * m + 2) / factorial(2 * m + 4));
  return r;
}
template <class T>
T seriesK2n(T x) {
  T r = 0;
  for (int m = kTerms - 1; m >= 0; --m) r = r * x + T((m % 2 ? 1.0 : -1.0) * (2 * m + 2) / factorial(2 * m + 5));
  return r;
}

template <class T>
struct Coefficients {
  T k1, k2, k1n, k2n;
};
// k1 = (1 - cos theta) / theta^2 = sinc(theta/2)^2 / 2 and the three above.
template <class T>
Coefficients<T> coefficients(T theta) {
  const T s = sinc(theta / T(2));
  Coefficients<T> c;
  c.k1 = T(0.5) * s * s;
  if (theta < T(2)) {
    const T x = theta * theta;
    c.k2 = seriesK2(x);
    c.k1n = seriesK1n(x);
    c.k2n = seriesK2n(x);
  } else {
    const T sn = std::sin(theta), cs = std::cos(theta);
    const T t2 = theta * theta;
    c.k2 = (theta - sn) / (t2 * theta);
    c.k1n = (T(2) * c.k1 * t2 - theta * sn) / (t2 * t2);
    c.k2n = (T(-2) * theta + T(3) * sn - theta * cs) / (t2 * t2 * theta);
  }
  return c;
}

template <class T>
glm::vec<3, T> rate(const glm::vec<3, T>& v, const glm::vec<3, T>& vd, const Coefficients<T>& c) {
  const glm::vec<3, T> cp = glm::cross(v, vd);
  return vd - c.k1 * cp + c.k2 * glm::cross(v, cp);
}

template <class T>
glm::vec<3, T> nonlinear(const glm::vec<3, T>& v, const glm::vec<3, T>& vd, const Coefficients<T>& c) {
  const glm::vec<3, T> cp = glm::cross(v, vd);
  const glm::vec<3, T> ccp = glm::cross(v, cp);
  const glm::vec<3, T> dccp = glm::cross(vd, cp);
  const T dp = glm::dot(v, vd);
  return dp * (c.k1n * cp + c.k2n * ccp) + c.k2 * dccp;
}

dmat3 skew(const dvec3& v) { return dmat3(dvec3(0, v.z, -v.y), dvec3(-v.z, 0, v.x), dvec3(v.y, -v.x, 0)); }

// SciPy's _angular_rate_to_rotvec_dot_matrix: I + S/2 + k S^2, k = (1 - (theta/2) cot(theta/2)) / theta^2.
dmat3 rateToRotvecDot(const dvec3& v) {
  const double theta = glm::length(v);
  double k;
  if (theta < 0.3) {
    const double x = theta * theta;  // the Bernoulli series; truncation < 1e-14 relative here
    k = 1.0 / 12 + x * (1.0 / 720 + x * (1.0 / 30240 + x * (1.0 / 1209600 + x * (1.0 / 47900160))));
  } else {
    k = (1.0 - 0.5 * theta / std::tan(0.5 * theta)) / (theta * theta);
  }
  const dmat3 s = skew(v);
  return dmat3(1.0) + 0.5 * s + k * (s * s);
}

// SciPy's _rotvec_dot_to_angular_rate_matrix: I - k1 S + k2 S^2.
dmat3 rotvecDotToRate(const dvec3& v) {
  const Coefficients<double> c = coefficients(glm::length(v));
  const dmat3 s = skew(v);
  return dmat3(1.0) - c.k1 * s + c.k2 * (s * s);
}

// log(q) for a unit q with w >= 0 as a rotation vector (angle <= pi).
dvec3 rotvecOf(const dquat& q) {
  const dvec3 u(q.x, q.y, q.z);
  const double n = glm::length(u);
  if (n == 0) return dvec3(0);
  return u * (2.0 * std::atan2(n, q.w) / n);
}

// exp of a pure-vector quaternion (0, u): (sin|u| u/|u|, cos|u|), as glm::exp.
dquat expPure(const dvec3& u) {
  const double a = glm::length(u);
  const dvec3 s = u * sinc(a);
  return quatFromXyzw(s.x, s.y, s.z, std::cos(a));
}

// The table's head: times hi/lo and the clamp range, as makeKeyframeTable.
void fillHead(KeyframeTable& table, std::span<const double> times, double origin, bool clamp,
              std::size_t segmentFloats) {
  const auto keys = static_cast<std::uint32_t>(times.size());
  table.keyCount = keys;
  table.segmentFloats = static_cast<std::uint32_t>(segmentFloats);
  table.data.assign(KeyframeTable::timesFloats(keys) + segmentFloats * (keys - 1), 0.0f);
  for (std::uint32_t i = 0; i < keys; ++i) {
    const double t = times[i] - origin;
    table.data[i] = static_cast<float>(t);
    table.data[keys + i] = static_cast<float>(t - double(table.data[i]));
  }
  const float inf = std::numeric_limits<float>::infinity();
  table.data[2 * keys] = clamp ? table.data[0] : -inf;
  table.data[2 * keys + 1] = clamp ? table.data[keys - 1] : inf;
}

// t_start, inv_dt, shift of segment i into s[0..2].
void fillFraction(float* s, const KeyframeTable& table, std::span<const double> times, double origin,
                  std::uint32_t i) {
  const double t0 = times[i] - origin, t1 = times[i + 1] - origin;
  const double invDt = 1.0 / (t1 - t0);
  s[0] = table.data[i];
  s[1] = static_cast<float>(invDt);
  s[2] = static_cast<float>((double(s[0]) - t0) * invDt);
}

void put(float* s, const dquat& q) {
  s[0] = static_cast<float>(q.x);
  s[1] = static_cast<float>(q.y);
  s[2] = static_cast<float>(q.z);
  s[3] = static_cast<float>(q.w);
}

// Segment i's cubic coefficients A, B, C in the fraction u (makeSplineTable's comment), double.
void cubicOf(std::span<const double> times, const RotationSplineSolution& sol, std::size_t i, dvec3& a, dvec3& b,
             dvec3& c) {
  const double dt = times[i + 1] - times[i];
  a = dt * sol.rates[i];
  b = 3.0 * sol.rotvecs[i] - 2.0 * dt * sol.rates[i] - dt * sol.rotvecDots[i];
  c = -2.0 * sol.rotvecs[i] + dt * sol.rates[i] + dt * sol.rotvecDots[i];
}

// The rotation at clamped time t on the spline segment at `s` (16 floats of makeSplineTable):
// q_s exp(v(u)), normalised; shared by rotationSpline and deskewSpline, so that they agree bit
// for bit.
glm::quat splineRotationOn(const float* s, float t) {
  const glm::vec3 a(s[4], s[5], s[6]), b(s[8], s[9], s[10]), c(s[12], s[13], s[14]);
  const float u = (t - s[7]) * s[11] + s[15];
  const glm::vec3 v = ((c * u + b) * u + a) * u;
  return normalize(multiply(quatFromXyzw(s[0], s[1], s[2], s[3]), splineExp(v)));
}

}  // namespace

std::vector<glm::dquat> chainHemispheres(std::span<const glm::dquat> rotations) {
  std::vector<dquat> q;
  q.reserve(rotations.size());
  for (const dquat& r : rotations) {
    dquat n = normalize(r);
    if (!q.empty() && glm::dot(q.back(), n) < 0) n = -n;
    q.push_back(n);
  }
  return q;
}

RotationSplineSolution solveRotationSpline(std::span<const double> times, std::span<const glm::dquat> rotations) {
  RotationSplineSolution s;
  s.times.assign(times.begin(), times.end());
  s.rotations = chainHemispheres(rotations);
  const std::size_t k = times.size();
  std::vector<double> dt(k - 1);
  for (std::size_t i = 0; i + 1 < k; ++i) {
    dt[i] = times[i + 1] - times[i];
    dquat d = glm::conjugate(s.rotations[i]) * s.rotations[i + 1];
    if (d.w < 0) d = -d;
    s.rotvecs.push_back(rotvecOf(glm::normalize(d)));
  }
  s.rates.assign(k, dvec3(0));
  s.rates[0] = s.rotvecs[0] / dt[0];
  s.rates[k - 1] = s.rotvecs[k - 2] / dt[k - 2];
  if (k == 2) {
    s.rotvecDots = {s.rates[0]};
    return s;
  }
  std::vector<dmat3> a(k - 1), aInv(k - 1);
  for (std::size_t i = 0; i + 1 < k; ++i) {
    a[i] = rateToRotvecDot(s.rotvecs[i]);
    aInv[i] = rotvecDotToRate(s.rotvecs[i]);
  }
  // Unknowns: the rates at knots 1 .. K-2 (row r = knot r + 1), SciPy's initial guess.
  const std::size_t n = k - 2;
  for (std::size_t j = 1; j + 1 < k; ++j) s.rates[j] = s.rotvecs[j - 1] / dt[j - 1];
  std::vector<dvec3> b0(n);
  std::vector<double> diag(n);
  for (std::size_t r = 0; r < n; ++r) {
    b0[r] = 6.0 * (s.rotvecs[r] / (dt[r] * dt[r]) + s.rotvecs[r + 1] / (dt[r + 1] * dt[r + 1]));
    diag[r] = 4.0 * (1.0 / dt[r] + 1.0 / dt[r + 1]);
  }
  b0[0] -= 2.0 / dt[0] * (aInv[0] * s.rates[0]);
  b0[n - 1] -= 2.0 / dt[k - 2] * (a[k - 2] * s.rates[k - 1]);
  std::vector<dmat3> cPrime(n);
  std::vector<dvec3> yPrime(n);
  s.converged = false;
  for (int iteration = 0; iteration < 100; ++iteration) {
    s.iterations = iteration + 1;
    // Block Thomas: lower block of row r is 2 A^-1(rotvec_r) / dt_r, upper 2 A(rotvec_(r+1)) / dt_(r+1).
    for (std::size_t r = 0; r < n; ++r) {
      const dvec3 b = b0[r] - nonlinear(s.rotvecs[r], a[r] * s.rates[r + 1], coefficients(glm::length(s.rotvecs[r])));
      dmat3 m = dmat3(diag[r]);
      dvec3 rhs = b;
      if (r > 0) {
        const dmat3 lower = (2.0 / dt[r]) * aInv[r];
        m -= lower * cPrime[r - 1];
        rhs -= lower * yPrime[r - 1];
      }
      const dmat3 mInv = glm::inverse(m);
      if (r + 1 < n) cPrime[r] = mInv * ((2.0 / dt[r + 1]) * a[r + 1]);
      yPrime[r] = mInv * rhs;
    }
    bool converged = true;
    dvec3 next = yPrime[n - 1];
    for (std::size_t r = n; r-- > 0;) {
      const dvec3 w = r + 1 < n ? yPrime[r] - cPrime[r] * next : yPrime[r];
      for (int c = 0; c < 3; ++c) {
        if (!(std::abs(w[c] - s.rates[r + 1][c]) <= 1e-13 * (1.0 + std::abs(w[c])))) converged = false;
      }
      s.rates[r + 1] = w;
      next = w;
    }
    if (converged) {
      s.converged = true;
      break;
    }
  }
  for (std::size_t i = 0; i + 1 < k; ++i) s.rotvecDots.push_back(a[i] * s.rates[i + 1]);
  return s;
}

KeyframeTable makeSplineTable(std::span<const double> times, const RotationSplineSolution& sol, double origin,
                              bool clamp) {
  KeyframeTable table;
  fillHead(table, times, origin, clamp, KeyframeTable::kSegmentFloats);
  const std::size_t head = KeyframeTable::timesFloats(table.keyCount);
  for (std::uint32_t i = 0; i + 1 < table.keyCount; ++i) {
    float* s = table.data.data() + head + KeyframeTable::kSegmentFloats * i;
    put(s, sol.rotations[i]);
    dvec3 a, b, c;
    cubicOf(times, sol, i, a, b, c);
    for (int j = 0; j < 3; ++j) {
      s[4 + j] = static_cast<float>(a[j]);
      s[8 + j] = static_cast<float>(b[j]);
      s[12 + j] = static_cast<float>(c[j]);
    }
    float f[3];
    fillFraction(f, table, times, origin, i);
    s[7] = f[0];
    s[11] = f[1];
    s[15] = f[2];
  }
  return table;
}

KeyframeTable makeSplinePoseTable(std::span<const double> times, const RotationSplineSolution& solution,
                                  std::span<const glm::dvec3> translations, double origin, bool clamp) {
  return detail::withTranslations(makeSplineTable(times, solution, origin, clamp), translations);
}

glm::vec3 deskewSpline(const float* table, std::uint32_t keyCount, float t, const glm::vec3& p, bool rotateOnly) {
  if (std::isnan(t)) return glm::vec3(t);
  t = std::min(std::max(t, table[2 * keyCount]), table[2 * keyCount + 1]);
  const std::uint32_t i = splineSegment(table, keyCount, t);
  const float* s = table + KeyframeTable::timesFloats(keyCount) + KeyframeTable::kPoseSegmentFloats * i;
  const glm::vec3 r = rotateUnit(splineRotationOn(s, t), p);
  if (rotateOnly) return r;
  const float u = (t - s[7]) * s[11] + s[15];
  const glm::vec3 tr(s[16] + u * s[20], s[17] + u * s[21], s[18] + u * s[22]);
  return glm::vec3(r.x + tr.x, r.y + tr.y, r.z + tr.z);
}

glm::dquat rotationSplineAt(std::span<const double> times, const RotationSplineSolution& solution, double t) {
  const std::size_t k = times.size();
  t = std::min(std::max(t, times.front()), times.back());
  // The largest i in [0, K - 2] with t_i <= t (splineSegment's choice).
  const auto after = std::upper_bound(times.begin(), times.end() - 1, t);
  const std::size_t i = std::min<std::size_t>(k - 2, static_cast<std::size_t>(std::max<std::ptrdiff_t>(
                                                         0, (after - times.begin()) - 1)));
  dvec3 a, b, c;
  cubicOf(times, solution, i, a, b, c);
  const double u = (t - times[i]) / (times[i + 1] - times[i]);
  const dvec3 v = ((c * u + b) * u + a) * u;
  const double theta = glm::length(v);
  const dvec3 h = v * (0.5 * sinc(0.5 * theta));
  return normalize(solution.rotations[i] * quatFromXyzw(h.x, h.y, h.z, std::cos(0.5 * theta)));
}

std::uint32_t splineSegment(const float* times, std::uint32_t keyCount, float t) {
  std::uint32_t lo = 0, hi = keyCount - 1;
  while (hi - lo > 1) {
    const std::uint32_t mid = (lo + hi) >> 1;
    if (times[mid] < t || (times[mid] == t && times[keyCount + mid] <= 0.0f)) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return lo;
}

glm::quat splineExp(const glm::vec3& v) {
  const float theta = std::sqrt(glm::dot(v, v));
  const float h = 0.5f * sinc(0.5f * theta);
  return quatFromXyzw(h * v.x, h * v.y, h * v.z, std::cos(0.5f * theta));
}

glm::vec3 splineAngularRate(const glm::vec3& v, const glm::vec3& vd) {
  return rate(v, vd, coefficients(std::sqrt(glm::dot(v, v))));
}

glm::vec3 splineAngularAcceleration(const glm::vec3& v, const glm::vec3& vd, const glm::vec3& vdd) {
  const Coefficients<float> c = coefficients(std::sqrt(glm::dot(v, v)));
  return rate(v, vdd, c) + nonlinear(v, vd, c);
}

SplineSample rotationSpline(const float* table, std::uint32_t keyCount, float t) {
  if (std::isnan(t)) {
    const glm::vec3 nan(t);
    return {quatFromXyzw(t, t, t, t), nan, nan};
  }
  t = std::min(std::max(t, table[2 * keyCount]), table[2 * keyCount + 1]);
  const std::uint32_t i = splineSegment(table, keyCount, t);
  const float* s = table + KeyframeTable::timesFloats(keyCount) + KeyframeTable::kSegmentFloats * i;
  const glm::vec3 a(s[4], s[5], s[6]), b(s[8], s[9], s[10]), c(s[12], s[13], s[14]);
  const float u = (t - s[7]) * s[11] + s[15];
  const float invDt = s[11];
  const glm::vec3 v = ((c * u + b) * u + a) * u;
  const glm::vec3 vd = ((3.0f * c * u + 2.0f * b) * u + a) * invDt;
  const glm::vec3 vdd = (6.0f * c * u + 2.0f * b) * (invDt * invDt);
  const Coefficients<float> k = coefficients(std::sqrt(glm::dot(v, v)));
  SplineSample out;
  out.rotation = splineRotationOn(s, t);
  out.angularVelocity = rate(v, vd, k);
  out.angularAcceleration = rate(v, vdd, k) + nonlinear(v, vd, k);
  return out;
}

std::vector<glm::dquat> squadControls(std::span<const glm::dquat> q) {
  std::vector<dquat> s(q.begin(), q.end());
  for (std::size_t i = 1; i + 1 < q.size(); ++i) {
    const dquat inv = glm::conjugate(q[i]);
    dquat dn = q[i + 1] * inv, dp = q[i - 1] * inv;
    const dvec3 ln = rotvecOf(glm::normalize(dn)) * 0.5, lp = rotvecOf(glm::normalize(dp)) * 0.5;
    s[i] = glm::normalize(expPure((ln + lp) / -4.0) * q[i]);
  }
  return s;
}

KeyframeTable makeSquadTable(std::span<const double> times, std::span<const glm::dquat> rotations, double origin,
                             bool clamp) {
  const std::vector<dquat> q = chainHemispheres(rotations);
  const std::vector<dquat> ctl = squadControls(q);
  KeyframeTable table;
  fillHead(table, times, origin, clamp, KeyframeTable::kPoseSegmentFloats);
  const std::size_t head = KeyframeTable::timesFloats(table.keyCount);
  for (std::uint32_t i = 0; i + 1 < table.keyCount; ++i) {
    float* s = table.data.data() + head + KeyframeTable::kPoseSegmentFloats * i;
    put(s, q[i]);
    put(s + 4, q[i + 1]);
    put(s + 8, ctl[i]);
    put(s + 12, ctl[i + 1]);
    fillFraction(s + 16, table, times, origin, i);
    const SlerpArc<double> aq = slerpArc(q[i], q[i + 1], SlerpPath::Direct);
    const SlerpArc<double> as = slerpArc(ctl[i], ctl[i + 1], SlerpPath::Direct);
    s[19] = static_cast<float>(aq.omega);
    s[20] = static_cast<float>(aq.sincOmega);
    s[21] = static_cast<float>(as.omega);
    s[22] = static_cast<float>(as.sincOmega);
  }
  return table;
}

glm::quat squadKeyframes(const float* table, std::uint32_t keyCount, float t) {
  if (std::isnan(t)) return quatFromXyzw(t, t, t, t);
  t = std::min(std::max(t, table[2 * keyCount]), table[2 * keyCount + 1]);
  const std::uint32_t i = splineSegment(table, keyCount, t);
  const float* s = table + KeyframeTable::timesFloats(keyCount) + KeyframeTable::kPoseSegmentFloats * i;
  const float u = (t - s[16]) * s[17] + s[18];
  const SlerpArc<float> aq{quatFromXyzw(s[0], s[1], s[2], s[3]), quatFromXyzw(s[4], s[5], s[6], s[7]), s[19], s[20]};
  const SlerpArc<float> as{quatFromXyzw(s[8], s[9], s[10], s[11]), quatFromXyzw(s[12], s[13], s[14], s[15]), s[21],
                           s[22]};
  return slerp(slerpOnArc(aq, u), slerpOnArc(as, u), 2.0f * u * (1.0f - u), SlerpPath::Direct);
}

}  // namespace vkrot::ref
