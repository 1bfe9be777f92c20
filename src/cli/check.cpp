#include "check.hpp"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>
#include <glm/vec4.hpp>

namespace vkrot::cli {
namespace {

// Points smaller than this are compared in absolute terms, so that a device that flushes
// denormals to zero (Vulkan allows it) is not reported as wrong.
const double kTinyNorm = std::ldexp(1.0, -100);

glm::dquat toDouble(const glm::quat& q) {
  return ref::quatFromXyzw<double>(q.x, q.y, q.z, q.w);
}
glm::quat toFloat(const glm::dquat& q) {
  return ref::quatFromXyzw<float>(static_cast<float>(q.x), static_cast<float>(q.y),
                                  static_cast<float>(q.z), static_cast<float>(q.w));
}

template <class F>
PointDeviation comparePoints(std::span<const glm::vec3> in, std::span<const glm::vec3> out,
                             F&& reference) {
  PointDeviation d;
  d.count = in.size();
  for (std::size_t i = 0; i < in.size(); ++i) {
    const glm::dvec3 diff = glm::dvec3(out[i]) - glm::dvec3(reference(in[i]));
    const double abs = glm::length(diff);
    const double rel = abs / (FLT_EPSILON * std::max(glm::length(glm::dvec3(in[i])), kTinyNorm));
    d.maxAbs = std::max(d.maxAbs, abs);
    // `!(rel <= max)` also catches a NaN.
    if (!(rel <= d.maxRel)) {
      d.maxRel = rel;
      d.worst = i;
    }
  }
  return d;
}

template <class F>
QuatDeviation compareQuats(std::span<const glm::quat> out, F&& reference) {
  QuatDeviation d;
  d.count = out.size();
  for (std::size_t i = 0; i < out.size(); ++i) {
    const glm::dvec4 a(out[i].x, out[i].y, out[i].z, out[i].w);
    const glm::quat r = reference(i);
    const glm::dvec4 b(r.x, r.y, r.z, r.w);
    const double abs = glm::length(a - b);
    const double angle = 2 * std::atan2(abs, glm::length(a + b));
    d.maxAbs = std::max(d.maxAbs, abs);
    d.maxNormEps = std::max(d.maxNormEps, std::fabs(glm::length(a) - 1) / FLT_EPSILON);
    if (!(angle <= d.maxAngle)) {
      d.maxAngle = angle;
      d.worst = i;
    }
  }
  return d;
}

}  // namespace

PointDeviation checkRotate(const glm::quat& q, std::span<const glm::vec3> in,
                           std::span<const glm::vec3> out) {
  const glm::quat unit = toFloat(ref::normalize(toDouble(q)));
  return comparePoints(in, out, [&](const glm::vec3& p) { return ref::rotateUnit(unit, p); });
}

PointDeviation checkRotateAxisAngle(const glm::dvec3& axis, double angle,
                                    std::span<const glm::vec3> in, std::span<const glm::vec3> out) {
  const double length = std::hypot(axis.x, axis.y, axis.z);
  if (length == 0) {  // angle 0 (the flags reject anything else): the identity
    return comparePoints(in, out, [](const glm::vec3& p) { return p; });
  }
  const glm::vec3 k(axis / length);
  const double h = std::sin(0.5 * angle);
  const auto c = static_cast<float>(std::cos(angle));
  const auto s = static_cast<float>(std::sin(angle));
  const auto omc = static_cast<float>(2 * h * h);
  return comparePoints(in, out,
                       [&](const glm::vec3& p) { return ref::rodriguesRotate(k, c, s, omc, p); });
}

QuatDeviation checkSlerpArc(const glm::quat& q0, const glm::quat& q1, std::span<const float> t,
                            std::span<const glm::quat> out, ref::SlerpPath path) {
  const auto arcD = ref::slerpArc(toDouble(q0), toDouble(q1), path);
  const ref::SlerpArc<float> arc{toFloat(arcD.a), toFloat(arcD.b), static_cast<float>(arcD.omega),
                                 static_cast<float>(arcD.sincOmega)};
  return compareQuats(out, [&](std::size_t i) { return ref::slerpOnArc(arc, t[i]); });
}

QuatDeviation checkSlerpEach(std::span<const glm::quat> q0, std::span<const glm::quat> q1,
                             std::span<const float> t, std::span<const glm::quat> out,
                             ref::SlerpPath path) {
  return compareQuats(out, [&](std::size_t i) { return ref::slerp(q0[i], q1[i], t[i], path); });
}

}  // namespace vkrot::cli
