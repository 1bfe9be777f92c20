// PoseArc: the de-skew's per-point R(s) o + t(s) in double, as a rotation about the slerp's
// fixed axis (pose.hpp).
#include <cmath>

#include <glm/geometric.hpp>

#include "vkrot/pose.hpp"

namespace vkrot {

PoseArc::PoseArc(const Pose& a, const Pose& b) {
  q0_ = ref::normalize(a.rotation);
  glm::dquat q1 = ref::normalize(b.rotation);
  if (glm::dot(q0_, q1) < 0) q1 = -q1;
  const glm::dquat delta = ref::multiply(q1, ref::conjugate(q0_));
  const glm::dvec3 v(delta.x, delta.y, delta.z);
  const double s = glm::length(v);
  if (s > 0) {
    k_ = v / s;
    theta_ = 2 * std::atan2(s, delta.w);
  }
  t0_ = a.translation;
  dt_ = b.translation - a.translation;
}

PoseArc::Point PoseArc::point(const glm::dvec3& o) const {
  const glm::dvec3 v = ref::rotate(q0_, o);
  return {v, glm::cross(k_, v), k_ * glm::dot(k_, v), o == glm::dvec3(0.0)};
}

glm::dvec3 PoseArc::at(const Point& p, double s) const {
  glm::dvec3 out = t0_ + s * dt_;
  if (!p.zero) {
    const double phi = s * theta_;
    const double c = std::cos(phi), sn = std::sin(phi);
    const double half = std::sin(0.5 * phi);
    out += p.v * c + p.kxv * sn + p.kkv * (2 * half * half);
  }
  return out;
}

}  // namespace vkrot
