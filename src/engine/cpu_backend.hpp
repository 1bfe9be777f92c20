// The CPU backend: the engine's operations as loops over the scalar reference (vkrot::ref),
// applying exactly the float formulas the kernels use. Arguments are already validated.
#pragma once

#include <span>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "vkrot/engine.hpp"

namespace vkrot::engine {

void cpuRotateUnit(const glm::quat& unit, ConstPointSpan in, PointSpan out);
void cpuRotateEach(std::span<const glm::quat> q, ConstPointSpan in, PointSpan out);
void cpuRodrigues(const glm::vec3& k, float c, float s, float omc, ConstPointSpan in, PointSpan out);
void cpuRodriguesEach(std::span<const glm::vec4> axisAngle, ConstPointSpan in, PointSpan out);
void cpuTransformRigid(const glm::quat& unit, const glm::vec3& t, ConstPointSpan in, PointSpan out);
void cpuDeskew(const ref::SlerpArc<float>& arc, const glm::vec3& t0, const glm::vec3& dt,
               std::span<const float> tau, bool rotateOnly, ConstPointSpan in, PointSpan out);
void cpuSlerpEach(std::span<const glm::quat> q0, std::span<const glm::quat> q1,
                  std::span<const float> t, std::span<glm::quat> out, SlerpPath path);
void cpuSlerpArc(const ref::SlerpArc<float>& arc, std::span<const float> t, std::span<glm::quat> out);
void cpuComposeEach(std::span<const glm::quat> a, std::span<const glm::quat> b, std::span<glm::quat> out);
void cpuComposeRight(std::span<const glm::quat> a, const glm::quat& b, std::span<glm::quat> out);

}  // namespace vkrot::engine
