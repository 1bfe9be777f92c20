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

// The bound factor of one element (see QuatDeviation).
double slerpBoundFactor(const glm::dquat& a, const glm::dquat& b, double t, ref::SlerpPath path) {
  double factor = std::max(1.0, std::max(std::fabs(t), std::fabs(1 - t)) / 1.5);
  const double dot = glm::dot(glm::normalize(a), glm::normalize(b));
  if (path == ref::SlerpPath::Direct && dot < 0) {
    factor *= 2 / std::sqrt(std::max(1e-300, 1 - dot * dot));
  }
  return factor;
}

QuatDeviation compareQuats(std::span<const glm::quat> q0, std::span<const glm::quat> q1,
                           std::span<const float> t, std::span<const glm::quat> out,
                           ref::SlerpPath path) {
  QuatDeviation d;
  d.count = out.size();
  for (std::size_t i = 0; i < out.size(); ++i) {
    const glm::dquat a = toDouble(q0.size() == 1 ? q0[0] : q0[i]);
    const glm::dquat b = toDouble(q1.size() == 1 ? q1[0] : q1[i]);
    const glm::dquat exact = ref::slerp(a, b, static_cast<double>(t[i]), path);
    const glm::dvec4 e(exact.x, exact.y, exact.z, exact.w);
    const glm::dvec4 r(out[i].x, out[i].y, out[i].z, out[i].w);
    const double length = glm::length(r);
    glm::dvec4 u = r / length;
    if (glm::dot(u, e) < 0) u = -u;  // q and -q are the same rotation
    const double angle = 2 * std::atan2(glm::length(u - e), glm::length(u + e));
    const double use = angle / (kSlerpBoundAngle * slerpBoundFactor(a, b, t[i], path));
    d.maxAngle = std::max(d.maxAngle, angle);
    d.maxNormEps = std::max(d.maxNormEps, std::fabs(length - 1) / FLT_EPSILON);
    // `!(use <= max)` also catches a NaN.
    if (!(use <= d.maxBoundUse)) {
      d.maxBoundUse = use;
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
  return compareQuats(std::span(&q0, 1), std::span(&q1, 1), t, out, path);
}

QuatDeviation checkSlerpEach(std::span<const glm::quat> q0, std::span<const glm::quat> q1,
                             std::span<const float> t, std::span<const glm::quat> out,
                             ref::SlerpPath path) {
  return compareQuats(q0, q1, t, out, path);
}

}  // namespace vkrot::cli
