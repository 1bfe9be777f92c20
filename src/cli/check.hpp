// slerp --check: measure the engine's slerp against the exact slerp in double, element by
// element, with the documented bounds of vkrot/bounds.hpp. (rotate --check is the point-cloud
// job's: JobOptions::check.)
#pragma once

#include <cfloat>
#include <cstddef>
#include <span>

#include <glm/gtc/quaternion.hpp>

#include "vkrot/bounds.hpp"
#include "vkrot/reference.hpp"

namespace vkrot::cli {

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
  bool withinBound() const { return maxBoundUse <= 1 && maxNormEps <= bounds::kSlerpNormEps; }
};

// Engine::slerp(q0, q1, t, out) with one arc, against the exact slerp of q0 -> q1.
QuatDeviation checkSlerpArc(const glm::quat& q0, const glm::quat& q1, std::span<const float> t,
                            std::span<const glm::quat> out, ref::SlerpPath path);
// The element-wise Engine::slerp, against the exact slerp of each pair.
QuatDeviation checkSlerpEach(std::span<const glm::quat> q0, std::span<const glm::quat> q1,
                             std::span<const float> t, std::span<const glm::quat> out,
                             ref::SlerpPath path);

}  // namespace vkrot::cli
