// Host-side preparation of uniform parameters: validated, then reduced in double precision to
// the float values the kernels (and the CPU backend) consume.
#pragma once

#include <string_view>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

#include "vkrot/pose.hpp"
#include "vkrot/reference.hpp"

namespace vkrot::engine {

// q/|q| computed in double, rounded to float. Every normalisation here scales by the largest
// |component| first (ref::normalize, ref::normalizeScaled), so any finite non-zero input, float
// subnormals and double 1e-300..1e300 included, gives its direction's rotation.
// Error(InvalidArgument) for a zero or non-finite q, naming `what` (e.g. "rotate: the quaternion").
glm::quat unitQuaternion(const glm::quat& q, std::string_view what);

// Rodrigues parameters: unit axis k, cos, sin and 1 - cos = 2 sin^2(angle/2), all in double.
struct RodriguesParams {
  glm::vec3 k;
  float c, s, omc;
};
// Error(InvalidArgument) for a non-finite axis or angle, or a zero axis with a non-zero angle
// (a zero axis with angle 0 is the identity).
RodriguesParams rodriguesParams(const glm::dvec3& axis, double angle, std::string_view what);

// The slerp arc of q0 -> q1 set up in double, rounded to float. Error(InvalidArgument) for zero
// or non-finite endpoints.
ref::SlerpArc<float> slerpArc(const glm::quat& q0, const glm::quat& q1, ref::SlerpPath path,
                              std::string_view what);

// A pose for transform_rigid: the rotation normalised in double, then it and the translation
// rounded to float. Error(InvalidArgument), naming `what` (e.g. "transform: the pose's"), for a
// zero or non-finite rotation or a translation that is not finite or does not fit in float.
struct RigidParams {
  glm::quat q;
  glm::vec3 t;
};
RigidParams rigidParams(const Pose& pose, std::string_view what);

// Two poses for deskew: the slerp arc of start -> end on the shortest path set up in double
// (ref::slerpArc<double>), the start translation t0 and dt = t1 - t0 computed in double, all
// rounded to float. Errors as rigidParams, naming "<call>: the start pose's" / "the end pose's".
struct DeskewParams {
  ref::SlerpArc<float> arc;
  glm::vec3 t0, dt;
};
DeskewParams deskewParams(const Pose& start, const Pose& end, std::string_view call);

}  // namespace vkrot::engine
