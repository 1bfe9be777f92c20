// The glm and Eigen peer loops, declared once per build of them (bench/peers.hpp includes this
// inside bench::peers and bench::peers_native; no include guard on purpose).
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

