// The engine's validated operations as gpu::Dispatches, for the code that records them itself
// (vkrot::Recorder, src/engine/record.cpp) rather than running them through a backend. The same
// functions build every host-array call (engine.cpp), so arguments are checked, and parameters
// prepared, in one place.
#pragma once

#include <span>

#include "gpu/runtime.hpp"
#include "vkrot/engine.hpp"

namespace vkrot::engine::builders {

gpu::Dispatch rotate(const glm::quat& q, ConstPointSpan in, PointSpan out);
gpu::Dispatch rotateEach(std::span<const glm::quat> q, ConstPointSpan in, PointSpan out);
gpu::Dispatch rotateAxisAngle(const glm::dvec3& axis, double angle, ConstPointSpan in, PointSpan out);
gpu::Dispatch rotateAxisAngleEach(std::span<const glm::vec4> axisAngle, ConstPointSpan in, PointSpan out);
gpu::Dispatch transform(const Pose& pose, ConstPointSpan in, PointSpan out);
gpu::Dispatch transformInterpolated(const Pose& start, const Pose& end, std::span<const float> tau,
                                    ConstPointSpan in, PointSpan out, bool rotateOnly);
gpu::Dispatch slerp(std::span<const glm::quat> q0, std::span<const glm::quat> q1, std::span<const float> t,
                    std::span<glm::quat> out, SlerpPath path);
gpu::Dispatch slerpArc(const glm::quat& q0, const glm::quat& q1, std::span<const float> t,
                       std::span<glm::quat> out, SlerpPath path);
gpu::Dispatch compose(std::span<const glm::quat> a, std::span<const glm::quat> b, std::span<glm::quat> out);
gpu::Dispatch composeRight(std::span<const glm::quat> a, const glm::quat& b, std::span<glm::quat> out);

}  // namespace vkrot::engine::builders
