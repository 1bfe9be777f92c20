// Reductions on arrays: the weighted mean rotation, align_vectors (Kabsch) and rigid alignment
// with known correspondences (Umeyama) (the Engine methods in engine.hpp).
//
// How they run, on every backend: the sums are reduced on the device in blocks (each block's
// terms formed in float and added with Kahan compensation on Vulkan and the CPU reference; on
// CpuFast four terms at a time pairwise in float, then in double), the block partials and the
// tail are added in double on the host, and the small eigenproblem / SVD is solved on the host
// in double (Eigen). Each input is read once.
//
// Error bounds (eps = 2^-24, float inputs taken as exact):
//   - every accumulated entry is within a few eps of the sum of its terms' magnitudes: the
//     terms' own rounding in float, plus the accumulation's 2 eps + O(eps^2) of sum |term| on
//     every backend (Kahan in float blocks of 64 on Vulkan and Cpu; four terms pairwise in
//     float, then double, on CpuFast):
//       mean, |M_ij - exact| <= 13 eps sum w (the term w q_i q_j / |q|^2: |q|^2 4 eps, the
//         division 1 eps on the CPU paths and within Vulkan's 2.5 ULP <= 5 eps on a device,
//         two products; so 9 eps on Cpu and CpuFast);
//       alignment, <= 6 eps sum |w a_r b_c| for the cross-covariance (the centring of a and b,
//         w a and the product: 4 eps) and <= 8 eps of the sum of the terms for w |a|^2,
//         w |b|^2 and w a.b;
//   - mean: the rotation's angle error is <= 2 * 13 eps * 4 sum w / (lambda1 - lambda2), the
//     eigengap of M (Davis-Kahan); for well-clustered inputs (gap ~ sum w) that is ~ 6e-6 rad
//     at worst and measured ~1e-7;
//   - alignment: the rotation's angle error is <= 2 * ||dB|| / (s2 + s3) (the two smaller
//     singular values, after the reflection fix), with ||dB|| <= 6 eps * 3 sum w |a||b|.
#pragma once

#include <array>
#include <cstddef>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

#include "vkrot/export.hpp"

VKROT_API_BEGIN
namespace vkrot {

// Engine::meanRotation's result: SciPy's Rotation.mean (the chordal L2 mean, Markley et al.
// 2007): the unit eigenvector of M = sum w_i q_i q_i^T / |q_i|^2 with the largest eigenvalue.
struct MeanRotation {
  glm::dquat rotation{1.0, 0.0, 0.0, 0.0};  // unit; sign chosen so that w >= 0
  std::array<double, 4> eigenvalues{};      // of M / sum w, ascending (the last is the mean's)
  double weightSum = 0.0;                   // sum w (the count when unweighted)
};

// Engine::alignVectors's result: SciPy 1.10's Rotation.align_vectors(a, b, weights,
// return_sensitivity=True): `rotation` best maps b onto a (a_i ~ R b_i).
struct VectorAlignment {
  glm::dquat rotation{1.0, 0.0, 0.0, 0.0};  // unit, w >= 0
  std::array<double, 9> matrix{1, 0, 0, 0, 1, 0, 0, 0, 1};  // R, row-major
  // sqrt(max(sum w (|a|^2 + |b|^2) - 2 tr(R^T B), 0)), B = sum w a b^T: SciPy's rssd.
  double rssd = 0.0;
  // SciPy's sensitivity matrix, row-major: mean(w) / zeta * (kappa I + B B^T); non-finite where
  // the rotation is not unique (zeta = 0).
  std::array<double, 9> sensitivity{};
  // The rotation is not uniquely defined: B has rank <= 1 (one pair, collinear vectors: second
  // singular value <= 2^-17 of the first) or is zero. Then `rotation` is the smallest rotation
  // taking b's direction onto a's (identity when B = 0); SciPy 1.10 warns and returns one of
  // the optimal rotations.
  bool degenerate = false;
};

// Engine::umeyama's result: Eigen's umeyama(src, dst, withScaling): dst_i ~ scale R src_i + t,
// the least-squares similarity (rigid when scale is 1), with the RMS residual.
struct RigidAlignment {
  glm::dquat rotation{1.0, 0.0, 0.0, 0.0};  // unit, w >= 0
  std::array<double, 9> matrix{1, 0, 0, 0, 1, 0, 0, 0, 1};  // R, row-major
  double scale = 1.0;
  glm::dvec3 translation{0.0};
  // sqrt(sum |scale R src_i + t - dst_i|^2 / n), from the sums: |rms^2 - exact| <= 24 eps
  // (var dst + scale^2 var src), i.e. ~ sqrt(eps) times the clouds' extent for a residual near 0
  // (recompute it from the points where that matters, as `vkrot align` does).
  double rms = 0.0;
  bool degenerate = false;  // the points are collinear or coincide: the rotation is not unique
  // The 4x4 row-major matrix [scale R | t; 0 0 0 1].
  std::array<double, 16> matrix4() const;
};

}  // namespace vkrot

VKROT_API_END
