// What vkrot is measured against: the memory-bandwidth limit and the CPU loops a user would
// write with glm or Eigen. Each function is one whole pass over the data, compiled in its own
// translation unit with the project's flags, so what is timed is the loop as a user's build gets
// it. Points are updated in place (as vkrot::Engine::rotate(q, points) does); quaternions are
// stored x, y, z, w, the memory order of glm::quat and Eigen::Quaternionf alike.
#pragma once

#include <cstddef>
#include <span>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

namespace bench::peers {

// ---- the limit: an in-place read + write stream, p[i] = p[i] * k (k = 1 in practice, but
// opaque to the compiler), 4-wide SSE2 (the x86-64 baseline), 4 vectors per iteration.
void streamScale(float* p, std::size_t n, float k);
// The same over `threads` std::threads, each streaming its own contiguous slice `passes` times
// (threads are started once per call, not once per pass, so small buffers are not swamped by
// thread start-up).
void streamScaleThreads(float* p, std::size_t n, float k, unsigned threads, int passes);

// ---- rotate by one unit quaternion, in place
void glmRotate(const glm::quat& q, std::span<glm::vec3> points);        // p = q * p
void glmRotate(const glm::quat& q, std::span<glm::vec4> points);        // xyz = q * xyz, w kept
void eigenQuatRotate(const glm::quat& q, std::span<glm::vec3> points);  // col = q * col
void eigenQuatRotate(const glm::quat& q,
                     std::span<glm::vec4> points);  // Map<Matrix3Xf, OuterStride<4>>
// R = q.toRotationMatrix(); R × Map<Matrix3Xf> (xyzw: Map<Matrix3Xf, 0, OuterStride<4>>).
void eigenMatrixRotate(const glm::quat& q, std::span<glm::vec3> points);
void eigenMatrixRotate(const glm::quat& q, std::span<glm::vec4> points);
// M = [R 0; 0 1] (4 × 4) × Map<Matrix4Xf>: whole xyzw columns, w kept by the 1.
void eigenMatrix4Rotate(const glm::quat& q, std::span<glm::vec4> points);

// ---- Rodrigues by one axis-angle (axis of any non-zero length, radians), in place
// R = mat3(glm::rotate(mat4(1), angle, axis)), then p = R * p.
void glmMatrixRodrigues(const glm::vec3& axis, float angle, std::span<glm::vec3> points);
// p cos + (k × p) sin + k (k·p)(1 − cos), with k, sin, cos computed once per pass.
void glmFormulaRodrigues(const glm::vec3& axis, float angle, std::span<glm::vec3> points);
// R = AngleAxisf(angle, axis.normalized()).toRotationMatrix(); R × Map<Matrix3Xf>.
void eigenMatrixRodrigues(const glm::vec3& axis, float angle, std::span<glm::vec3> points);

// ---- element-wise slerp: out[i] = slerp(q0[i], q1[i], t[i]) (both take the shortest path)
void glmSlerp(std::span<const glm::quat> q0, std::span<const glm::quat> q1,
              std::span<const float> t, std::span<glm::quat> out);
void eigenSlerp(std::span<const glm::quat> q0, std::span<const glm::quat> q1,
                std::span<const float> t, std::span<glm::quat> out);

}  // namespace bench::peers
