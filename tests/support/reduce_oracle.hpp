// Long-double oracles for the reductions (mean rotation, align_vectors, Umeyama): the same
// definitions (SciPy's Rotation.mean, SciPy 1.10's align_vectors, Eigen's umeyama) computed from
// the float inputs in long double, with Eigen's solvers in long double.
#pragma once

#include <cmath>
#include <cstddef>
#include <span>

// GCC 12 reports Eigen's fixed-size SVD members as maybe-uninitialized (a known false
// positive); off for the files that use this oracle.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <glm/gtc/quaternion.hpp>

namespace vkrot::test {

using LMat3 = Eigen::Matrix<long double, 3, 3>;
using LMat4 = Eigen::Matrix<long double, 4, 4>;
using LVec3 = Eigen::Matrix<long double, 3, 1>;
using LVec4 = Eigen::Matrix<long double, 4, 1>;

struct MeanOracle {
  LVec4 q;       // xyzw, unit, w >= 0
  LVec4 lambda;  // eigenvalues of M (not divided by sum w), ascending
  long double weightSum = 0;
};

inline MeanOracle meanOracle(std::span<const glm::quat> q, std::span<const float> w) {
  LMat4 m = LMat4::Zero();
  long double sw = 0;
  for (std::size_t i = 0; i < q.size(); ++i) {
    const LVec4 v(q[i].x, q[i].y, q[i].z, q[i].w);
    const long double wi = w.empty() ? 1.0L : w[i];
    m += (wi / v.squaredNorm()) * v * v.transpose();
    sw += wi;
  }
  const Eigen::SelfAdjointEigenSolver<LMat4> eig(m);
  MeanOracle r;
  r.q = eig.eigenvectors().col(3).normalized();
  if (r.q(3) < 0) r.q = -r.q;
  r.lambda = eig.eigenvalues();
  r.weightSum = sw;
  return r;
}

// The angle (radians) between two rotations given as unit quaternions (either sign).
inline long double rotationAngle(const LVec4& a, const LVec4& b) {
  const long double d = std::fabs(a.dot(b));
  const long double s = std::sqrt(std::max<long double>((a - b).squaredNorm(), 0));
  const long double t = std::sqrt(std::max<long double>((a + b).squaredNorm(), 0));
  (void)d;
  return 2 * std::atan2(std::min(s, t), std::max(s, t));
}
inline LVec4 toL(const glm::dquat& q) { return LVec4(q.x, q.y, q.z, q.w); }

// The angle between two rotation matrices.
inline long double matrixAngle(const LMat3& a, const LMat3& b) {
  const Eigen::Quaternion<long double> qa(a), qb(b);
  return rotationAngle(LVec4(qa.x(), qa.y(), qa.z(), qa.w()).normalized(),
                       LVec4(qb.x(), qb.y(), qb.z(), qb.w()).normalized());
}

struct KabschOracle {
  LMat3 r;
  LVec3 s;  // singular values after the reflection fix
  long double rssd = 0;
  LMat3 sensitivity;
  long double magnitude = 0;  // sum w |a| |b|
};

// points: stride floats each.
inline KabschOracle kabschOracle(const float* a, const float* b, unsigned stride, std::size_t n,
                                 std::span<const float> w) {
  LMat3 bm = LMat3::Zero();
  long double sq = 0, sw = 0, mag = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const LVec3 va(a[stride * i], a[stride * i + 1], a[stride * i + 2]);
    const LVec3 vb(b[stride * i], b[stride * i + 1], b[stride * i + 2]);
    const long double wi = w.empty() ? 1.0L : w[i];
    bm += wi * va * vb.transpose();
    sq += wi * (va.squaredNorm() + vb.squaredNorm());
    sw += wi;
    mag += wi * va.norm() * vb.norm();
  }
  const Eigen::JacobiSVD<LMat3> svd(bm, Eigen::ComputeFullU | Eigen::ComputeFullV);
  LMat3 u = svd.matrixU();
  LVec3 s = svd.singularValues();
  if ((u * svd.matrixV().transpose()).determinant() < 0) {
    s(2) = -s(2);
    u.col(2) = -u.col(2);
  }
  KabschOracle r;
  r.r = u * svd.matrixV().transpose();
  r.s = s;
  r.rssd = std::sqrt(std::max<long double>(sq - 2 * s.sum(), 0));
  const long double zeta = (s(0) + s(1)) * (s(1) + s(2)) * (s(2) + s(0));
  const long double kappa = s(0) * s(1) + s(1) * s(2) + s(2) * s(0);
  r.sensitivity = (sw / n) / zeta * (kappa * LMat3::Identity() + bm * bm.transpose());
  r.magnitude = mag;
  return r;
}

// Eigen's umeyama in long double: dst ~ c R src + t. Returns the 4x4 transform and the RMS.
inline Eigen::Matrix<long double, 4, 4> umeyamaOracle(const float* src, const float* dst, unsigned stride,
                                                      std::size_t n, bool withScaling, long double* rms) {
  Eigen::Matrix<long double, 3, Eigen::Dynamic> s(3, n), d(3, n);
  for (std::size_t i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) {
      s(k, static_cast<Eigen::Index>(i)) = src[stride * i + static_cast<std::size_t>(k)];
      d(k, static_cast<Eigen::Index>(i)) = dst[stride * i + static_cast<std::size_t>(k)];
    }
  }
  const Eigen::Matrix<long double, 4, 4> t = Eigen::umeyama(s, d, withScaling);
  if (rms) {
    const auto mapped = (t.topLeftCorner<3, 3>() * s).colwise() + t.topRightCorner<3, 1>();
    *rms = std::sqrt((mapped - d).squaredNorm() / static_cast<long double>(n));
  }
  return t;
}

}  // namespace vkrot::test
