// vkrot::Engine's operations, each as one gpu::Dispatch that any ExecBackend runs: the arguments
// validated first (Error(Kind::InvalidArgument) naming the call and the argument: mismatched
// lengths, partial overlaps, zero or non-finite uniform parameters), the uniform parameters
// prepared in double and stored as the kernel's parameter struct (gpu::setParams), the arrays
// bound to the kernel's bindings. The spans must outlive the Dispatch.
#pragma once

#include <span>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "gpu/runtime.hpp"
#include "vkrot/engine.hpp"
#include "vkrot/pose.hpp"
#include "vkrot/reference.hpp"

namespace vkrot::engine {

gpu::Dispatch rotateOp(const glm::quat& q, ConstPointSpan in, PointSpan out);
gpu::Dispatch rotateEachOp(std::span<const glm::quat> q, ConstPointSpan in, PointSpan out);
gpu::Dispatch rodriguesOp(const glm::dvec3& axis, double angle, ConstPointSpan in, PointSpan out);
gpu::Dispatch rodriguesEachOp(std::span<const glm::vec4> axisAngle, ConstPointSpan in, PointSpan out);
gpu::Dispatch transformOp(const Pose& pose, ConstPointSpan in, PointSpan out);
// transformInterpolated: tau per point; rotateOnly for normals and directions.
gpu::Dispatch deskewOp(const Pose& start, const Pose& end, std::span<const float> tau,
                       ConstPointSpan in, PointSpan out, bool rotateOnly);
gpu::Dispatch slerpEachOp(std::span<const glm::quat> q0, std::span<const glm::quat> q1,
                          std::span<const float> t, std::span<glm::quat> out, ref::SlerpPath path);
gpu::Dispatch slerpArcOp(const glm::quat& q0, const glm::quat& q1, std::span<const float> t,
                         std::span<glm::quat> out, ref::SlerpPath path);
gpu::Dispatch composeEachOp(std::span<const glm::quat> a, std::span<const glm::quat> b,
                            std::span<glm::quat> out);
gpu::Dispatch composeRightOp(std::span<const glm::quat> a, const glm::quat& b, std::span<glm::quat> out);

}  // namespace vkrot::engine
