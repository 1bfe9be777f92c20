// The reductions' reference: block sums (reduce_mean.comp, reduce_pairs.comp) and host solves in
// double with Eigen (a 4x4 symmetric eigenproblem, a 3x3 SVD).
#include "vkrot/reference_reduce.hpp"

#include <cmath>
#include <limits>

// GCC 12 reports Eigen's fixed-size SVD members as maybe-uninitialized (a known false positive).
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <Eigen/Dense>

#include "vkrot/reference.hpp"

namespace vkrot::ref {
namespace {

constexpr float kFloatMax = std::numeric_limits<float>::max();

template <std::size_t N>
struct Kahan {
  std::array<float, N> s{}, c{};
  void add(std::size_t k, float t) {
    const float y = t - c[k];
    const float u = s[k] + y;
    c[k] = (u - s[k]) - y;
    s[k] = u;
  }
};

// The float terms of one quaternion record (false: left out).
bool meanTerms(const float* q, float w, std::array<float, 11>& t) {
  const float n2 = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
  const float f = w / n2;
  if (!(n2 > 0.0f && n2 <= kFloatMax && w >= 0.0f && w <= kFloatMax && std::fabs(f) <= kFloatMax)) {
    return false;
  }
  const float fx = f * q[0], fy = f * q[1], fz = f * q[2], fw = f * q[3];
  t = {fx * q[0], fx * q[1], fx * q[2], fx * q[3], fy * q[1], fy * q[2], fy * q[3],
       fz * q[2], fz * q[3], fw * q[3], w};
  return true;
}

bool pairTerms(const float* pa, const float* pb, float w, const float* oa, const float* ob,
               std::array<float, 18>& t) {
  const float a[3] = {pa[0] - oa[0], pa[1] - oa[1], pa[2] - oa[2]};
  const float b[3] = {pb[0] - ob[0], pb[1] - ob[1], pb[2] - ob[2]};
  const float wa[3] = {w * a[0], w * a[1], w * a[2]};
  const float aa = wa[0] * a[0] + wa[1] * a[1] + wa[2] * a[2];
  const float bb = w * (b[0] * b[0] + b[1] * b[1] + b[2] * b[2]);
  const float ab = wa[0] * b[0] + wa[1] * b[1] + wa[2] * b[2];
  if (!(w >= 0.0f && w <= kFloatMax && std::fabs(aa) <= kFloatMax && std::fabs(bb) <= kFloatMax &&
        std::fabs(ab) <= kFloatMax)) {
    return false;
  }
  t = {w, wa[0], wa[1], wa[2], w * b[0], w * b[1], w * b[2], aa,
       wa[0] * b[0], wa[0] * b[1], wa[0] * b[2], wa[1] * b[0], wa[1] * b[1], wa[1] * b[2],
       wa[2] * b[0], wa[2] * b[1], wa[2] * b[2], bb};
  return true;
}

Eigen::Matrix3d rowMajor3(const double* m) {
  Eigen::Matrix3d r;
  r << m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8];
  return r;
}

glm::dquat toQuat(const Eigen::Matrix3d& r) {
  Eigen::Quaterniond q(r);
  q.normalize();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  return quatFromWxyz<double>(q.w(), q.x(), q.y(), q.z());
}

std::array<double, 9> toRowMajor(const Eigen::Matrix3d& r) {
  return {r(0, 0), r(0, 1), r(0, 2), r(1, 0), r(1, 1), r(1, 2), r(2, 0), r(2, 1), r(2, 2)};
}

// Kabsch rotation of B = sum a b^T (maps b onto a), SciPy's reflection fix; rank <= 1 gives the
// smallest rotation taking v0 onto u0. s: the singular values after the fix.
Eigen::Matrix3d kabschRotation(const Eigen::Matrix3d& b, Eigen::Vector3d& s, bool& degenerate) {
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(b, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d u = svd.matrixU();
  const Eigen::Matrix3d v = svd.matrixV();
  s = svd.singularValues();
  if ((u * v.transpose()).determinant() < 0.0) {
    s(2) = -s(2);
    u.col(2) = -u.col(2);
  }
  degenerate = !(s(1) > std::ldexp(s(0), -17));
  if (!degenerate) return u * v.transpose();
  if (!(s(0) > 0.0)) return Eigen::Matrix3d::Identity();
  return Eigen::Quaterniond::FromTwoVectors(v.col(0), u.col(0)).toRotationMatrix();
}

}  // namespace

void meanBlockKahan(const float* q, const float* w, std::size_t n, float* out) {
  Kahan<12> k;
  std::array<float, 11> t;
  for (std::size_t i = 0; i < n; ++i) {
    if (!meanTerms(q + 4 * i, w ? w[i] : 1.0f, t)) {
      k.add(11, 1.0f);
      continue;
    }
    for (std::size_t j = 0; j < 11; ++j) k.add(j, t[j]);
  }
  for (std::size_t j = 0; j < kMeanSums; ++j) out[j] = k.s[j];
}

void meanSumsDouble(const float* q, const float* w, std::size_t n, double* out) {
  std::array<float, 11> t;
  for (std::size_t i = 0; i < n; ++i) {
    if (!meanTerms(q + 4 * i, w ? w[i] : 1.0f, t)) {
      out[11] += 1.0;
      continue;
    }
    for (std::size_t j = 0; j < 11; ++j) out[j] += t[j];
  }
}

void pairsBlockKahan(const float* a, const float* b, unsigned stride, const float* w, std::size_t n,
                     const float* offsetA, const float* offsetB, float* out) {
  Kahan<20> k;
  std::array<float, 18> t;
  for (std::size_t i = 0; i < n; ++i) {
    if (!pairTerms(a + stride * i, b + stride * i, w ? w[i] : 1.0f, offsetA, offsetB, t)) {
      k.add(18, 1.0f);
      continue;
    }
    for (std::size_t j = 0; j < 18; ++j) k.add(j, t[j]);
  }
  for (std::size_t j = 0; j < kPairSums; ++j) out[j] = k.s[j];
}

void pairsSumsDouble(const float* a, const float* b, unsigned stride, const float* w, std::size_t n,
                     const float* offsetA, const float* offsetB, double* out) {
  std::array<float, 18> t;
  for (std::size_t i = 0; i < n; ++i) {
    if (!pairTerms(a + stride * i, b + stride * i, w ? w[i] : 1.0f, offsetA, offsetB, t)) {
      out[18] += 1.0;
      continue;
    }
    for (std::size_t j = 0; j < 18; ++j) out[j] += t[j];
  }
}

MeanRotation meanFromSums(const std::array<double, kMeanSums>& s) {
  Eigen::Matrix4d m;  // order x, y, z, w
  m << s[0], s[1], s[2], s[3],  //
      s[1], s[4], s[5], s[6],   //
      s[2], s[5], s[7], s[8],   //
      s[3], s[6], s[8], s[9];
  const double weightSum = s[10];
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eig(m / weightSum);
  Eigen::Vector4d v = eig.eigenvectors().col(3).normalized();
  if (v(3) < 0.0) v = -v;
  MeanRotation r;
  r.rotation = quatFromWxyz<double>(v(3), v(0), v(1), v(2));
  for (int i = 0; i < 4; ++i) r.eigenvalues[static_cast<std::size_t>(i)] = eig.eigenvalues()(i);
  r.weightSum = weightSum;
  return r;
}

VectorAlignment kabschFromSums(const std::array<double, kPairSums>& s, std::size_t n) {
  const Eigen::Matrix3d b = rowMajor3(&s[8]);
  Eigen::Vector3d sv;
  VectorAlignment r;
  const Eigen::Matrix3d rot = kabschRotation(b, sv, r.degenerate);
  r.rotation = toQuat(rot);
  r.matrix = toRowMajor(rot);
  r.rssd = std::sqrt(std::max(s[7] + s[17] - 2.0 * (rot.transpose() * b).trace(), 0.0));
  const double zeta = (sv(0) + sv(1)) * (sv(1) + sv(2)) * (sv(2) + sv(0));
  const double kappa = sv(0) * sv(1) + sv(1) * sv(2) + sv(2) * sv(0);
  const double meanW = s[0] / static_cast<double>(n);
  const Eigen::Matrix3d sens =
      (meanW / zeta) * (kappa * Eigen::Matrix3d::Identity() + b * b.transpose());
  r.sensitivity = toRowMajor(sens);
  return r;
}

RigidAlignment umeyamaFromSums(const std::array<double, kPairSums>& s, const double* offsetA,
                               const double* offsetB, bool withScaling) {
  const double n = s[0];
  const Eigen::Vector3d ma(s[1] / n, s[2] / n, s[3] / n);  // centroids of the shifted sets
  const Eigen::Vector3d mb(s[4] / n, s[5] / n, s[6] / n);
  // Centred second moments (dst = a, src = b): sigma = sum a' b'^T / n - ma mb^T.
  const Eigen::Matrix3d sigma = rowMajor3(&s[8]) / n - ma * mb.transpose();
  const double varA = std::max(s[7] / n - ma.squaredNorm(), 0.0);
  const double varB = std::max(s[17] / n - mb.squaredNorm(), 0.0);
  Eigen::Vector3d sv;
  RigidAlignment r;
  const Eigen::Matrix3d rot = kabschRotation(sigma, sv, r.degenerate);
  const double trace = (rot.transpose() * sigma).trace();
  r.scale = withScaling && varB > 0.0 ? trace / varB : 1.0;
  const Eigen::Vector3d ca = ma + Eigen::Vector3d(offsetA[0], offsetA[1], offsetA[2]);
  const Eigen::Vector3d cb = mb + Eigen::Vector3d(offsetB[0], offsetB[1], offsetB[2]);
  const Eigen::Vector3d t = ca - r.scale * rot * cb;
  r.rotation = toQuat(rot);
  r.matrix = toRowMajor(rot);
  r.translation = glm::dvec3(t(0), t(1), t(2));
  r.rms = std::sqrt(std::max(varA + r.scale * r.scale * varB - 2.0 * r.scale * trace, 0.0));
  return r;
}

}  // namespace vkrot::ref

namespace vkrot {

std::array<double, 16> RigidAlignment::matrix4() const {
  const auto& m = matrix;
  return {scale * m[0], scale * m[1], scale * m[2], translation.x,
          scale * m[3], scale * m[4], scale * m[5], translation.y,
          scale * m[6], scale * m[7], scale * m[8], translation.z,
          0.0,          0.0,          0.0,          1.0};
}

}  // namespace vkrot
