// Rigid-body poses in double precision on the host: a rotation and a translation, p' = R p + t.
// No Vulkan; the Engine rounds a Pose to float only when it hands it to a kernel
// (Engine::transform, Engine::transformInterpolated).
//
// Conventions (DESIGN.md): glm::dquat is stored x, y, z, w — build it with
// vkrot::ref::quatFromWxyz / quatFromXyzw. Right-handed, counter-clockwise positive angles in
// radians. Matrices are row-major, as in text. compose(a, b) applies b first, then a (like the
// matrix product A·B and ref::multiply).
//
// Accuracy: every operation here is a few double operations on unit quaternions, so it is
// exact to a few units of DBL_EPSILON relative to the magnitudes involved (|t|, |p|) — far below
// the float32 kernels' errors.
#pragma once

#include <array>
#include <span>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

#include "vkrot/export.hpp"
#include "vkrot/reference.hpp"

VKROT_API_BEGIN
namespace vkrot {

struct OffsetPose;

// A rigid transform p' = R p + t. `rotation` is a unit quaternion (every factory below makes
// one; an operation given a non-unit one uses rotation/|rotation|, as the kernels do).
struct Pose {
  glm::dquat rotation = ref::quatFromWxyz(1.0, 0.0, 0.0, 0.0);
  glm::dvec3 translation = glm::dvec3(0.0);

  // Tolerance of fromMatrix: max |(R^T R - I)_ij|, |det R - 1| and the distance of the last row
  // of a 4x4 matrix from (0, 0, 0, 1) may each be at most this much.
  static constexpr double kMatrixTolerance = 1e-6;

  // The identity: p' = p.
  static Pose identity();

  // Rotation `rotation` (normalised here, in double) followed by translation `translation`.
  // Error(InvalidArgument) for a zero or non-finite quaternion or a non-finite translation.
  static Pose fromRotation(const glm::dquat& rotation,
                           const glm::dvec3& translation = glm::dvec3(0.0));

  // Rotation about the point `center` instead of the origin: p' = R (p - c) + c, i.e.
  // t = c - R c (so apply(center) == center up to double rounding). Errors as fromRotation.
  static Pose aboutCenter(const glm::dquat& rotation, const glm::dvec3& center);

  // From a row-major 3x3 rotation (9 values) or 4x4 rigid transform (16 values: rotation in
  // the upper-left 3x3, translation in the last column, last row 0 0 0 1). The rotation part
  // must be orthonormal with determinant +1 within `tolerance` (checks: max |(R^T R - I)_ij|,
  // |det R - 1|, and for 4x4 max |last row - (0, 0, 0, 1)|); it is then converted with
  // ref::fromMatrix (Shepperd's method), so a matrix that is off by δ <= tolerance gives a
  // pose whose rotation differs from the matrix's action by O(δ) |p|. Error(InvalidArgument)
  // names the check that failed and by how much (a scale, a shear, a reflection, a perspective
  // row, a non-finite element, a wrong element count).
  static Pose fromMatrix(std::span<const double> rowMajor, double tolerance = kMatrixTolerance);

  // From Euler angles (radians) in the sequence `seq` (ref::fromEuler: any of the 12 sequences,
  // intrinsic or extrinsic), then the translation. Errors as fromRotation.
  static Pose fromEuler(const ref::EulerSequence& seq, const glm::dvec3& angles,
                        const glm::dvec3& translation = glm::dvec3(0.0));

  // The row-major 4x4 matrix [R t; 0 0 0 1] (ref::toMatrix for R).
  std::array<double, 16> toMatrix() const;

  // R p + t (ref::rotate in double: rotation by rotation/|rotation|).
  glm::dvec3 apply(const glm::dvec3& p) const;
  // R v: the rotation only, for directions and normals.
  glm::dvec3 rotate(const glm::dvec3& v) const;

  // The inverse transform: R^-1 = conj(q), t' = -R^-1 t; compose(p, p.inverse()) is the
  // identity up to double rounding.
  Pose inverse() const;

  // What the host needs to transform points stored relative to an offset in double, p = o + r
  // with r in float (map coordinates near 4e6 m, where a float step is 0.25 m):
  //   p' = R p + t = R r + (R o + t) = outputOffset + local(r).
  // With one argument, outputOffset = R o + t (in double) and local = {R, 0}: the device only
  // rotates r, so the float error is ~8 eps |r| however far o is from the origin. With an
  // explicit outputOffset o', local = {R, R o + t - o'} (translation computed in double), for
  // keeping results near a chosen origin. For Engine::transformInterpolated, shift both poses
  // with a zero input offset (points in the sensor frame) and a common output offset: that only
  // moves the translations, which are interpolated linearly, so it is exact for every tau —
  // whereas R(tau) o is not linear in tau. Errors as fromRotation for a non-finite offset.
  OffsetPose offsetFor(const glm::dvec3& inputOffset) const;
  OffsetPose offsetFor(const glm::dvec3& inputOffset, const glm::dvec3& outputOffset) const;
};

// See Pose::offsetFor: points p = inputOffset + r become p' = outputOffset + local(r).
struct OffsetPose {
  Pose local;               // run on the device over the float r
  glm::dvec3 outputOffset;  // added back in double
};

// a∘b: b first, then a. R = Ra Rb (normalised), t = Ra tb + ta.
Pose compose(const Pose& a, const Pose& b);

// Interpolation a (s = 0) -> b (s = 1): rotation by ref::slerp<double> on the shortest path,
// translation ta + s (tb - ta); s outside [0, 1] extrapolates. Engine::transformInterpolated
// evaluates the same formula per point in float.
Pose interpolate(const Pose& a, const Pose& b, double s);

// interpolate(a, b, s).apply(o) for many s and a few fixed points o, in double, evaluated as
// the rotation it is: the shortest-path slerp from Ra to Rb is Ra followed by a rotation about
// one fixed (world) axis k by s * theta, so R(s) o is Rodrigues' formula about k applied to
// v = Ra o, plus ta + s (tb - ta). (The point-cloud de-skew adds it, per point, to the device's
// float result for points stored as o + r.) Accurate to a few DBL_EPSILON |o|.
class PoseArc {
 public:
  PoseArc(const Pose& a, const Pose& b);

  // Rodrigues' parts for one point o, computed once for many s.
  struct Point {
    glm::dvec3 v{0.0}, kxv{0.0}, kkv{0.0};
    bool zero = true;  // o == 0: only the translation moves
  };
  Point point(const glm::dvec3& o) const;
  // R(s) o + ta + s (tb - ta).
  glm::dvec3 at(const Point& p, double s) const;

 private:
  glm::dvec3 k_{0.0};
  double theta_ = 0;
  glm::dquat q0_ = ref::quatFromWxyz(1.0, 0.0, 0.0, 0.0);
  glm::dvec3 t0_{0.0}, dt_{0.0};
};

}  // namespace vkrot

VKROT_API_END
