#include "check.hpp"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>
#include <glm/vec4.hpp>

namespace vkrot::cli {
namespace {

glm::dquat toDouble(const glm::quat& q) {
  return ref::quatFromXyzw<double>(q.x, q.y, q.z, q.w);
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
    const double use = angle / (bounds::kSlerpAngle * slerpBoundFactor(a, b, t[i], path));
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
