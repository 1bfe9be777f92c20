// --check: recompute what the engine did with the scalar CPU reference (vkrot::ref), preparing
// the uniform parameters in double exactly as the engine documents, and measure how far apart
// the two results are.
#pragma once

#include <cfloat>
#include <cstddef>
#include <span>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

#include "vkrot/reference.hpp"

namespace vkrot::cli {

// The engine's documented accuracy (engine.hpp), which GPU and CPU results must also agree to.
inline constexpr double kRotateBoundEps = 8.0;     // |p' - ref| <= 8 FLT_EPSILON |p|
inline constexpr double kSlerpBoundAngle = 4e-7;   // radians
inline constexpr double kSlerpBoundNormEps = 4.0;  // | |q| - 1 | <= 4 FLT_EPSILON

struct PointDeviation {
  std::size_t count = 0;
  double maxAbs = 0;      // max |engine - reference| (Euclidean)
  double maxRel = 0;      // max |engine - reference| / (FLT_EPSILON |p|), |p| floored at 2^-100
  std::size_t worst = 0;  // index of the point with maxRel
  bool withinBound() const { return maxRel <= kRotateBoundEps; }
};

// Reference of Engine::rotate(q, in -> out): q normalised in double, rounded to float, then
// ref::rotateUnit in float.
PointDeviation checkRotate(const glm::quat& q, std::span<const glm::vec3> in,
                           std::span<const glm::vec3> out);
// Reference of Engine::rotateAxisAngle(axis, angle, in -> out): k = axis/|axis|, cos, sin and
// 2 sin^2(angle/2) in double, rounded to float, then ref::rodriguesRotate in float.
PointDeviation checkRotateAxisAngle(const glm::dvec3& axis, double angle,
                                    std::span<const glm::vec3> in, std::span<const glm::vec3> out);

// Slerp is checked against the exact result: ref::slerp in double on the same float inputs, so
// the figure is the engine's own error, comparable with the documented bound. The bound is
// 4e-7 rad of sphere angle for t in [-0.5, 1.5], growing in proportion to max(|t|, |1 - t|) / 1.5
// beyond (the error of the arc angle is multiplied by t), and by 2 / sin(Omega) on a direct path
// longer than pi/2 (the tests' conditioning, engine.hpp).
struct QuatDeviation {
  std::size_t count = 0;
  double maxAngle = 0;      // max sphere angle to the exact slerp, 2 atan2(|a - b|, |a + b|)
  double maxBoundUse = 0;   // max of angle / that element's bound; <= 1 passes
  double maxNormEps = 0;    // max | |engine| - 1 | / FLT_EPSILON
  std::size_t worst = 0;    // index of the element with maxBoundUse
  bool withinBound() const { return maxBoundUse <= 1 && maxNormEps <= kSlerpBoundNormEps; }
};

// Engine::slerp(q0, q1, t, out) with one arc, against the exact slerp of q0 -> q1.
QuatDeviation checkSlerpArc(const glm::quat& q0, const glm::quat& q1, std::span<const float> t,
                            std::span<const glm::quat> out, ref::SlerpPath path);
// The element-wise Engine::slerp, against the exact slerp of each pair.
QuatDeviation checkSlerpEach(std::span<const glm::quat> q0, std::span<const glm::quat> q1,
                             std::span<const float> t, std::span<const glm::quat> out,
                             ref::SlerpPath path);

}  // namespace vkrot::cli
