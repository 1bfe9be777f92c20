// Long-double oracle of the cubic rotation spline (SciPy RotationSpline's definition) for the
// tests: independent of ref::solveRotationSpline's code paths (a dense Gaussian elimination with
// partial pivoting instead of block Thomas, A as the numeric inverse of the rate matrix instead
// of its cot formula, the cubic in tau = t - t_i instead of the fraction u, closed forms above
// theta = 0.1 and short series below), rounded to double at the end.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <span>
#include <utility>
#include <vector>

#include <glm/gtc/quaternion.hpp>

#include "support/double_reference.hpp"

namespace vkrot::test {

class SplineOracle {
 public:
  using Real = long double;
  struct V3 {
    Real x = 0, y = 0, z = 0;
    V3 operator+(const V3& o) const { return {x + o.x, y + o.y, z + o.z}; }
    V3 operator-(const V3& o) const { return {x - o.x, y - o.y, z - o.z}; }
    V3 operator*(Real s) const { return {x * s, y * s, z * s}; }
    Real operator[](int i) const { return i == 0 ? x : i == 1 ? y : z; }
    Real& operator[](int i) { return i == 0 ? x : i == 1 ? y : z; }
  };
  struct M3 {
    Real m[3][3] = {};  // m[row][col]
    V3 operator*(const V3& v) const {
      V3 r;
      for (int i = 0; i < 3; ++i) r[i] = m[i][0] * v.x + m[i][1] * v.y + m[i][2] * v.z;
      return r;
    }
  };
  struct Sample {
    glm::dquat rotation;
    glm::dvec3 velocity, acceleration;
  };

  SplineOracle(std::span<const double> times, std::span<const glm::dquat> rotations) {
    const std::size_t k = times.size();
    for (std::size_t i = 0; i < k; ++i) {
      detail::Quat4 q = detail::normalized(detail::widen(rotations[i]));
      if (i > 0 && detail::dot(q, q_.back()) < 0) q = detail::negated(q);
      q_.push_back(q);
      t_.push_back(times[i]);
    }
    for (std::size_t i = 0; i + 1 < k; ++i) {
      dt_.push_back(t_[i + 1] - t_[i]);
      const detail::Quat4 c{-q_[i].x, -q_[i].y, -q_[i].z, q_[i].w};
      detail::Quat4 d = detail::hamilton(c, q_[i + 1]);
      if (d.w < 0) d = detail::negated(d);
      const Real n = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
      const Real s = n == 0 ? Real(2) / d.w : 2 * std::atan2(n, d.w) / n;
      rv_.push_back(V3{d.x * s, d.y * s, d.z * s});
    }
    rate_.assign(k, V3{});
    rate_[0] = rv_[0] * (1 / dt_[0]);
    rate_[k - 1] = rv_[k - 2] * (1 / dt_[k - 2]);
    if (k > 2) solve();
    for (std::size_t i = 0; i + 1 < k; ++i) vdEnd_.push_back(inverse(jr(rv_[i])) * rate_[i + 1]);
  }

  // The spline at time t (clamped to the key range): segment = the largest i <= K - 2 with t_i <= t.
  Sample at(Real t) const {
    const std::size_t k = t_.size();
    if (t < t_[0]) t = t_[0];
    if (t > t_[k - 1]) t = t_[k - 1];
    std::size_t i = 0;
    while (i + 2 < k && t_[i + 1] <= t) ++i;
    const Real h = dt_[i], tau = t - t_[i];
    const V3 c2 = rate_[i];
    const V3 c1 = (rv_[i] * 3 - rate_[i] * (2 * h) - vdEnd_[i] * h) * (1 / (h * h));
    const V3 c0 = (rv_[i] * -2 + rate_[i] * h + vdEnd_[i] * h) * (1 / (h * h * h));
    const V3 v = c0 * (tau * tau * tau) + c1 * (tau * tau) + c2 * tau;
    const V3 vd = c0 * (3 * tau * tau) + c1 * (2 * tau) + c2;
    const V3 vdd = c0 * (6 * tau) + c1 * 2;
    const Real theta = norm(v);
    const Real half = theta / 2;
    const Real sh = theta == 0 ? Real(0.5) : std::sin(half) / theta;
    const detail::Quat4 e{v.x * sh, v.y * sh, v.z * sh, std::cos(half)};
    Sample s;
    s.rotation = detail::narrow(detail::normalized(detail::hamilton(q_[i], e)));
    const V3 w = jr(v) * vd;
    const V3 a = jr(v) * vdd + nonlinear(v, vd);
    s.velocity = glm::dvec3(double(w.x), double(w.y), double(w.z));
    s.acceleration = glm::dvec3(double(a.x), double(a.y), double(a.z));
    return s;
  }

  // The angular rate at knot i and the largest |rate| and |v''| over the knots (error scales).
  glm::dvec3 knotRate(std::size_t i) const { return {double(rate_[i].x), double(rate_[i].y), double(rate_[i].z)}; }
  double rateScale() const {
    Real m = 0;
    for (const V3& r : rate_) m = std::max(m, norm(r));
    for (const V3& r : vdEnd_) m = std::max(m, norm(r));
    return double(m);
  }
  double secondDerivativeScale() const {
    Real m = 0;
    for (std::size_t i = 0; i < dt_.size(); ++i) {
      const Real h = dt_[i];
      const V3 c1 = (rv_[i] * 3 - rate_[i] * (2 * h) - vdEnd_[i] * h) * (1 / (h * h));
      const V3 c0 = (rv_[i] * -2 + rate_[i] * h + vdEnd_[i] * h) * (1 / (h * h * h));
      m = std::max(m, std::max(norm(c1 * 2), norm(c0 * (6 * h) + c1 * 2)));
    }
    return double(m);
  }
  int iterations() const { return iterations_; }

 private:
  static Real norm(const V3& v) { return std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z); }
  static V3 cross(const V3& a, const V3& b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
  }
  static Real dot(const V3& a, const V3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
  static M3 skew(const V3& v) {
    M3 s;
    s.m[0][1] = -v.z;
    s.m[0][2] = v.y;
    s.m[1][0] = v.z;
    s.m[1][2] = -v.x;
    s.m[2][0] = -v.y;
    s.m[2][1] = v.x;
    return s;
  }
  // (1 - cos)/theta^2, (theta - sin)/theta^3, and the non-linear term's two.
  static void coefficients(Real th, Real& k1, Real& k2, Real& k1n, Real& k2n) {
    const Real x = th * th;
    if (th < Real(0.1)) {
      k1 = Real(1) / 2 - x / 24 + x * x / 720 - x * x * x / 40320 + x * x * x * x / 3628800;
      k2 = Real(1) / 6 - x / 120 + x * x / 5040 - x * x * x / 362880 + x * x * x * x / 39916800;
      k1n = Real(1) / 12 - x / 180 + x * x / 6720 - x * x * x / 453600 + x * x * x * x / 47900160;
      k2n = Real(-1) / 60 + x / 1260 - x * x * 6 / 362880 + x * x * x * 8 / 39916800 - x * x * x * x * 10 / 6227020800;
      return;
    }
    const Real s = std::sin(th), c = std::cos(th);
    k1 = (1 - c) / x;
    k2 = (th - s) / (x * th);
    k1n = (-th * s - 2 * (c - 1)) / (x * x);
    k2n = (-2 * th + 3 * s - th * c) / (x * x * th);
  }
  static M3 jr(const V3& v) {
    Real k1, k2, k1n, k2n;
    coefficients(norm(v), k1, k2, k1n, k2n);
    const M3 s = skew(v);
    M3 r;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        Real s2 = 0;
        for (int l = 0; l < 3; ++l) s2 += s.m[i][l] * s.m[l][j];
        r.m[i][j] = (i == j ? 1 : 0) - k1 * s.m[i][j] + k2 * s2;
      }
    }
    return r;
  }
  static M3 inverse(const M3& a) {
    const auto& m = a.m;
    const Real det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                     m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                     m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    M3 r;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        const int r0 = (j + 1) % 3, r1 = (j + 2) % 3, c0 = (i + 1) % 3, c1 = (i + 2) % 3;
        r.m[i][j] = (m[r0][c0] * m[r1][c1] - m[r0][c1] * m[r1][c0]) / det;
      }
    }
    return r;
  }
  static V3 nonlinear(const V3& v, const V3& vd) {
    Real k1, k2, k1n, k2n;
    coefficients(norm(v), k1, k2, k1n, k2n);
    const V3 cp = cross(v, vd), ccp = cross(v, cp), dccp = cross(vd, cp);
    return (cp * k1n + ccp * k2n) * dot(v, vd) + dccp * k2;
  }

  // Continuity of the angular acceleration at knots 1 .. K-2 by fixed-point iteration, each
  // sweep a dense solve of the 3 (K - 2) linear equations.
  void solve() {
    const std::size_t k = t_.size(), n = k - 2, dim = 3 * n;
    for (std::size_t j = 1; j + 1 < k; ++j) rate_[j] = rv_[j - 1] * (1 / dt_[j - 1]);
    std::vector<M3> a, aInv;
    for (const V3& r : rv_) {
      aInv.push_back(jr(r));
      a.push_back(inverse(aInv.back()));
    }
    for (iterations_ = 1; iterations_ <= 200; ++iterations_) {
      std::vector<std::vector<Real>> m(dim, std::vector<Real>(dim + 1, 0));
      for (std::size_t r = 0; r < n; ++r) {
        // Row block r: knot j = r + 1, between segments r and r + 1.
        const Real dl = dt_[r], dr = dt_[r + 1];
        V3 rhs = rv_[r] * (6 / (dl * dl)) + rv_[r + 1] * (6 / (dr * dr)) - nonlinear(rv_[r], a[r] * rate_[r + 1]);
        if (r == 0) rhs = rhs - (aInv[0] * rate_[0]) * (2 / dl);
        if (r + 1 == n) rhs = rhs - (a[r + 1] * rate_[k - 1]) * (2 / dr);
        for (int i = 0; i < 3; ++i) {
          const std::size_t row = 3 * r + i;
          m[row][row] = 4 * (1 / dl + 1 / dr);
          for (int c = 0; c < 3; ++c) {
            if (r > 0) m[row][3 * (r - 1) + c] = 2 * aInv[r].m[i][c] / dl;
            if (r + 1 < n) m[row][3 * (r + 1) + c] = 2 * a[r + 1].m[i][c] / dr;
          }
          m[row][dim] = rhs[i];
        }
      }
      // Banded: 5 sub-diagonals; with row exchanges at most 10 super-diagonals.
      for (std::size_t c = 0; c < dim; ++c) {
        const std::size_t below = std::min(dim, c + 6), right = std::min(dim, c + 12);
        std::size_t p = c;
        for (std::size_t r = c + 1; r < below; ++r) {
          if (std::abs(m[r][c]) > std::abs(m[p][c])) p = r;
        }
        std::swap(m[p], m[c]);
        for (std::size_t r = c + 1; r < below; ++r) {
          const Real f = m[r][c] / m[c][c];
          if (f == 0) continue;
          for (std::size_t j = c; j < right; ++j) m[r][j] -= f * m[c][j];
          m[r][dim] -= f * m[c][dim];
        }
      }
      std::vector<Real> x(dim);
      for (std::size_t r = dim; r-- > 0;) {
        Real s = m[r][dim];
        for (std::size_t j = r + 1; j < std::min(dim, r + 12); ++j) s -= m[r][j] * x[j];
        x[r] = s / m[r][r];
      }
      Real change = 0, scale = 1;
      for (std::size_t r = 0; r < n; ++r) {
        const V3 w{x[3 * r], x[3 * r + 1], x[3 * r + 2]};
        change = std::max(change, norm(w - rate_[r + 1]));
        scale = std::max(scale, norm(w));
        rate_[r + 1] = w;
      }
      if (change <= Real(1e-17) * scale) break;
    }
  }

  std::vector<detail::Quat4> q_;
  std::vector<Real> t_, dt_;
  std::vector<V3> rv_, rate_, vdEnd_;
  int iterations_ = 0;
};

}  // namespace vkrot::test
