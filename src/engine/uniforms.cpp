#include "engine/uniforms.hpp"

#include <cmath>
#include <string>

#include "vkrot/error.hpp"

namespace vkrot::engine {
namespace {

[[noreturn]] void reject(std::string_view what, const std::string& why) {
  throw Error(Error::Kind::InvalidArgument, std::string(what) + " " + why);
}

glm::dquat checkedQuaternion(const glm::dquat& q, std::string_view what) {
  if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z) || !std::isfinite(q.w)) {
    reject(what, "has a non-finite component (NaN or Inf)");
  }
  if (q.x == 0 && q.y == 0 && q.z == 0 && q.w == 0) {
    reject(what, "is zero (0, 0, 0, 0), which is no rotation");
  }
  return q;
}

glm::dquat checkedQuaternion(const glm::quat& q, std::string_view what) {
  return checkedQuaternion(ref::quatFromXyzw<double>(q.x, q.y, q.z, q.w), what);
}

// v rounded to float; Error(InvalidArgument) if v is not finite or does not fit in float.
glm::vec3 checkedFloat(const glm::dvec3& v, std::string_view what) {
  if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z)) {
    reject(what, "has a non-finite component (NaN or Inf)");
  }
  const glm::vec3 f(v);
  if (!std::isfinite(f.x) || !std::isfinite(f.y) || !std::isfinite(f.z)) {
    reject(what, "does not fit in float (a component beyond 3.4e38)");
  }
  return f;
}

glm::quat toFloat(const glm::dquat& q) {
  return ref::quatFromXyzw<float>(static_cast<float>(q.x), static_cast<float>(q.y),
                                  static_cast<float>(q.z), static_cast<float>(q.w));
}

}  // namespace

glm::quat unitQuaternion(const glm::quat& q, std::string_view what) {
  return toFloat(ref::normalize(checkedQuaternion(q, what)));
}

RodriguesParams rodriguesParams(const glm::dvec3& axis, double angle, std::string_view what) {
  if (!std::isfinite(axis.x) || !std::isfinite(axis.y) || !std::isfinite(axis.z)) {
    reject(what, "axis has a non-finite component (NaN or Inf)");
  }
  if (!std::isfinite(angle)) reject(what, "angle is not finite");
  if (axis == glm::dvec3(0.0)) {
    if (angle != 0) reject(what, "axis is zero but the angle is not: the rotation is undefined");
    return {glm::vec3(1, 0, 0), 1.0f, 0.0f, 0.0f};
  }
  // Scaled by the largest |component| first: any finite non-zero axis, 1e300 or subnormal.
  const glm::dvec3 k = ref::normalizeScaled(axis);
  const double h = std::sin(0.5 * angle);
  return {glm::vec3(k), static_cast<float>(std::cos(angle)), static_cast<float>(std::sin(angle)),
          static_cast<float>(2.0 * h * h)};
}

ref::SlerpArc<float> slerpArc(const glm::quat& q0, const glm::quat& q1, ref::SlerpPath path,
                              std::string_view what) {
  const auto a = checkedQuaternion(q0, std::string(what) + " start quaternion");
  const auto b = checkedQuaternion(q1, std::string(what) + " end quaternion");
  const auto arc = ref::slerpArc(a, b, path);
  return {toFloat(arc.a), toFloat(arc.b), static_cast<float>(arc.omega),
          static_cast<float>(arc.sincOmega)};
}

RigidParams rigidParams(const Pose& pose, std::string_view what) {
  const glm::dquat q = checkedQuaternion(pose.rotation, std::string(what) + " rotation");
  const glm::vec3 t = checkedFloat(pose.translation, std::string(what) + " translation");
  return {toFloat(ref::normalize(q)), t};
}

DeskewParams deskewParams(const Pose& start, const Pose& end, std::string_view call) {
  const std::string s = std::string(call) + ": the start pose's";
  const std::string e = std::string(call) + ": the end pose's";
  const glm::dquat q0 = checkedQuaternion(start.rotation, s + " rotation");
  const glm::dquat q1 = checkedQuaternion(end.rotation, e + " rotation");
  const glm::vec3 t0 = checkedFloat(start.translation, s + " translation");
  (void)checkedFloat(end.translation, e + " translation");
  const glm::vec3 dt = checkedFloat(end.translation - start.translation,
                                    std::string(call) + ": the difference of the translations");
  const auto arc = ref::slerpArc(q0, q1, ref::SlerpPath::Shortest);
  return {{toFloat(arc.a), toFloat(arc.b), static_cast<float>(arc.omega),
           static_cast<float>(arc.sincOmega)},
          t0,
          dt};
}

}  // namespace vkrot::engine
