// Batched rotation conversions and element-wise quaternion operations on arrays (the Engine
// methods in engine.hpp): the formats, their memory layouts, conventions and error bounds.
//
// Conventions: quaternions are Hamilton, right-handed, counter-clockwise positive; a quaternion of
// any non-zero length stands for q/|q|. Angles are radians unless a layout says degrees.
// Matrices are 9 floats row-major, r(i, j) = m[3 i + j], with p' = R p. Outputs that have a
// sign choice take w >= 0 (matrix -> quaternion, rotation vectors, axis-angle); a quaternion
// read as a quaternion keeps its sign.
//
// Bounds (float32, every backend; the rotation error is the angle of the rotation between the
// result and the long-double oracle's; measured maxima are in the README):
//   quaternion -> matrix        <= 5 FLT_EPSILON per entry for a unit q; <= 6 for q of any
//                               length (its normalisation adds up to ~0.7: 5.6 measured)
//   matrix -> quaternion        rotation error <= 1.2e-6 rad (Shepperd: every trace). Input
//                               that is only nearly orthonormal (||M^T M - I|| <= 0.1, any
//                               uniform positive scale) is projected onto the nearest rotation
//                               (the orthogonal polar factor, by three Newton–Schulz steps)
//                               first; far-from-orthogonal or reflecting input gives a unit
//                               quaternion of no particular meaning
//   quaternion <-> rotation vector   exact near 0 and pi: <= 4 FLT_EPSILON max(1, angle) per
//                               component out; rotation error <= 1.2e-6 rad in (|r| <= 2 pi)
//   quaternion <-> axis-angle   angle <= 3 FLT_EPSILON pi; rotation error <= 1e-6 rad out,
//                               <= 6e-7 rad in
//   quaternion <-> Euler        all 12 sequences, intrinsic and extrinsic (SciPy's direct method):
//                               rotation error of the angles <= 1.5e-6 rad; at gimbal lock
//                               (middle angle within ~FLT_EPSILON of its limit) the third angle
//                               is 0 and the element's flag is 1, as SciPy does; Euler ->
//                               quaternion rotation error <= 6e-7 rad
//   normalize <= 2 FLT_EPSILON, inverse <= 3 FLT_EPSILON / |q| per component; conjugate exact
//   angleBetween                <= 8 FLT_EPSILON absolute (radians, in [0, pi])
//   rotationBetween             |R u - v| <= 1e-6 (unit u, v) and angle error <= 1e-6 rad,
//                               opposite vectors included
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "vkrot/export.hpp"
#include "vkrot/reference.hpp"

VKROT_API_BEGIN
namespace vkrot {

// How rotations are stored in a float array, one after another.
enum class RotationFormat : std::uint32_t {
  QuatXyzw = 0,   // 4 floats: x, y, z, w (glm::quat's and Eigen's memory order)
  QuatWxyz = 1,   // 4 floats: w, x, y, z
  Matrix = 2,     // 9 floats: 3x3 row-major
  RotVec = 3,     // 3 floats: axis * angle (angle in [0, pi] out)
  AxisAngle = 4,  // 4 floats: axis xyz (unit out), angle (in [0, pi] out)
  Euler = 5,      // 3 floats: the angles of `sequence`, in its order
};

// A format with its Euler sequence and angle unit (both read only where they apply).
struct RotationLayout {
  RotationFormat format = RotationFormat::QuatXyzw;
  ref::EulerSequence sequence{};  // Euler: axes and intrinsic/extrinsic (default intrinsic zyx)
  bool degrees = false;           // AxisAngle's angle and Euler's angles in degrees
};

// Floats per rotation of a format (4, 4, 9, 3, 4, 3).
constexpr std::size_t floatsPerRotation(RotationFormat f) {
  return f == RotationFormat::Matrix ? 9 : (f == RotationFormat::RotVec || f == RotationFormat::Euler ? 3 : 4);
}

// Parses the CLI's names: quat-wxyz, quat-xyzw, matrix, rotvec, axis-angle-deg, axis-angle-rad,
// euler-deg:SEQ, euler-rad:SEQ (SEQ as [e:|i:]zyx, intrinsic by default). Returns false and sets
// `error` for anything else.
bool parseRotationLayout(std::string_view text, RotationLayout& out, std::string& error);
// The name parseRotationLayout reads back.
std::string toString(const RotationLayout& layout);

}  // namespace vkrot

VKROT_API_END
