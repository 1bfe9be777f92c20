// Long-double references for interpolation along a trajectory (tests only): independent of the
// keyframe table and of the float formulas, built on double_reference.hpp's slerp power form.
#pragma once

#include <cstddef>
#include <span>

#include <glm/gtc/quaternion.hpp>

#include "support/double_reference.hpp"

namespace vkrot::test {

// SciPy Slerp at time t (long double): t clamped to the key range, segment i the largest in
// [0, K - 2] with keyTimes[i] < t (else 0), u = (t - t_i) / (t_(i+1) - t_i), and
// q_i (q_i^-1 q_(i+1))^u on the shortest path, rounded to double.
inline glm::dquat keyframeSlerpExact(std::span<const double> keyTimes, std::span<const glm::dquat> keyRotations,
                                     long double t) {
  using detail::Real;
  const std::size_t k = keyTimes.size();
  if (t < keyTimes[0]) t = keyTimes[0];
  if (t > keyTimes[k - 1]) t = keyTimes[k - 1];
  std::size_t i = 0;
  while (i + 2 < k && Real(keyTimes[i + 1]) < t) ++i;
  const Real u = (t - Real(keyTimes[i])) / (Real(keyTimes[i + 1]) - Real(keyTimes[i]));
  return detail::narrow(detail::normalized(
      detail::slerpPower(detail::widen(keyRotations[i]), detail::widen(keyRotations[i + 1]), u, true)));
}

// The pose at time t along K keyframe poses applied to p (long double): R(t) = keyframeSlerpExact
// of the rotations, T(t) = T_i + u (T_(i+1) - T_i) on the same segment; T omitted when rotateOnly.
inline glm::dvec3 deskewKeyframesExact(std::span<const double> keyTimes, std::span<const glm::dquat> keyRotations,
                                       std::span<const glm::dvec3> keyTranslations, long double t,
                                       const glm::dvec3& p, bool rotateOnly) {
  using detail::Real;
  const std::size_t k = keyTimes.size();
  if (t < keyTimes[0]) t = keyTimes[0];
  if (t > keyTimes[k - 1]) t = keyTimes[k - 1];
  std::size_t i = 0;
  while (i + 2 < k && Real(keyTimes[i + 1]) < t) ++i;
  const Real u = (t - Real(keyTimes[i])) / (Real(keyTimes[i + 1]) - Real(keyTimes[i]));
  const detail::Quat4 r = detail::normalized(
      detail::slerpPower(detail::widen(keyRotations[i]), detail::widen(keyRotations[i + 1]), u, true));
  const Real v[3] = {p.x, p.y, p.z};
  Real o[3];
  detail::rotateByMatrix(r, v, o);
  glm::dvec3 out;
  for (int c = 0; c < 3; ++c) {
    const Real a = keyTranslations[i][c], b = keyTranslations[i + 1][c];
    out[c] = static_cast<double>(o[c] + (rotateOnly ? Real(0) : a + u * (b - a)));
  }
  return out;
}

}  // namespace vkrot::test
