// Smooth interpolation along a trajectory (Engine::rotationSpline, Engine::squadKeyframes in
// engine.hpp): the C2 cubic rotation spline with SciPy RotationSpline's definition, with its
// angular velocity and acceleration, and GLM's squad. Keyframes, query times, the time origin
// and out-of-range queries are as for keyframe slerp (vkrot/trajectory.hpp, KeyframeOptions).
#pragma once

#include <span>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

#include "vkrot/export.hpp"
#include "vkrot/trajectory.hpp"

VKROT_API_BEGIN
namespace vkrot {

// What Engine::rotationSpline writes, one element per query time; an empty span is not
// computed (each output is its own pass over the queries). The spans may not share memory with
// the query times or with each other.
struct SplineOutputs {
  // Unit rotations R(t) (SciPy: spline(t)).
  std::span<glm::quat> rotations;
  // Angular velocity omega(t) in rad per time unit of keyTimes, in the rotating frame (SciPy:
  // spline(t, 1)): dR/dt = R [omega]x, i.e. dq/dt = q (omega, 0) / 2.
  std::span<glm::vec3> angularVelocity;
  // Angular acceleration d omega / dt (SciPy: spline(t, 2)), rad per time unit squared.
  std::span<glm::vec3> angularAcceleration;
};

}  // namespace vkrot

VKROT_API_END
