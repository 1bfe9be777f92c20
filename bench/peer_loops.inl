// The glm and Eigen peer loops (bench/peers.hpp), compiled twice: by peers.cpp into
// bench::peers with the project's flags, and by peers_native.cpp into bench::peers_native with
// -O3 -march=native. VKROT_PEERS_NAMESPACE names the namespace.
#include <algorithm>
#include <cmath>
#include <span>

#include <Eigen/Geometry>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>

namespace bench::VKROT_PEERS_NAMESPACE {
namespace {

using Eigen::Index;
using Points3 = Eigen::Map<Eigen::Matrix3Xf>;
using Points3Of4 = Eigen::Map<Eigen::Matrix3Xf, 0, Eigen::OuterStride<4>>;
using Points4 = Eigen::Map<Eigen::Matrix4Xf>;

Points3 asEigen(std::span<glm::vec3> p) {
  return {&p.data()->x, 3, static_cast<Index>(p.size())};
}
Points3Of4 asEigenXyz(std::span<glm::vec4> p) {
  return {&p.data()->x, 3, static_cast<Index>(p.size()), Eigen::OuterStride<4>(4)};
}

Eigen::Map<const Eigen::Quaternionf> asEigen(const glm::quat& q) {
  return Eigen::Map<const Eigen::Quaternionf>(&q.x);
}

// m × cols in place. `cols = m * cols` would be Eigen's idiom, but Eigen assumes the product
// aliases its destination and evaluates it into a temporary as large as the whole buffer (a
// malloc and an extra pass per call); a small fixed-size block keeps the traffic to one read and
// one write of each point, as in every other path.
template <int Rows, class Cols>
void multiplyInPlace(const Eigen::Matrix<float, Rows, Rows>& m, Cols cols) {
  constexpr Index kBlock = 128;
  Eigen::Matrix<float, Rows, kBlock> tmp;
  const Index n = cols.cols();
  Index j = 0;
  for (; j + kBlock <= n; j += kBlock) {
    auto block = cols.template middleCols<kBlock>(j);
    tmp.noalias() = m * block;
    block = tmp;
  }
  if (j < n) {
    auto block = cols.middleCols(j, n - j);
    Eigen::Matrix<float, Rows, Eigen::Dynamic, 0, Rows, kBlock> rest;
    rest.noalias() = m * block;
    block = rest;
  }
}

}  // namespace

void glmRotate(const glm::quat& q, std::span<glm::vec3> points) {
  for (auto& p : points) p = q * p;
}

void glmRotate(const glm::quat& q, std::span<glm::vec4> points) {
  for (auto& p : points) p = glm::vec4(q * glm::vec3(p), p.w);
}

void eigenQuatRotate(const glm::quat& q, std::span<glm::vec3> points) {
  const Eigen::Quaternionf e = asEigen(q);
  auto m = asEigen(points);
  for (Index j = 0; j < m.cols(); ++j) m.col(j) = e * m.col(j);
}

void eigenQuatRotate(const glm::quat& q, std::span<glm::vec4> points) {
  const Eigen::Quaternionf e = asEigen(q);
  auto m = asEigenXyz(points);
  for (Index j = 0; j < m.cols(); ++j) m.col(j) = e * m.col(j);
}

void eigenMatrixRotate(const glm::quat& q, std::span<glm::vec3> points) {
  multiplyInPlace<3>(asEigen(q).toRotationMatrix(), asEigen(points));
}

void eigenMatrixRotate(const glm::quat& q, std::span<glm::vec4> points) {
  multiplyInPlace<3>(asEigen(q).toRotationMatrix(), asEigenXyz(points));
}

void eigenMatrix4Rotate(const glm::quat& q, std::span<glm::vec4> points) {
  Eigen::Matrix4f m = Eigen::Matrix4f::Identity();
  m.topLeftCorner<3, 3>() = asEigen(q).toRotationMatrix();
  multiplyInPlace<4>(m, Points4(&points.data()->x, 4, static_cast<Index>(points.size())));
}

void glmMatrixRodrigues(const glm::vec3& axis, float angle, std::span<glm::vec3> points) {
  const glm::mat3 r(glm::rotate(glm::mat4(1.0f), angle, axis));
  for (auto& p : points) p = r * p;
}

void glmFormulaRodrigues(const glm::vec3& axis, float angle, std::span<glm::vec3> points) {
  const glm::vec3 k = glm::normalize(axis);
  const float c = std::cos(angle), s = std::sin(angle), omc = 1.0f - c;
  for (auto& p : points) p = p * c + glm::cross(k, p) * s + k * (glm::dot(k, p) * omc);
}

void eigenMatrixRodrigues(const glm::vec3& axis, float angle, std::span<glm::vec3> points) {
  const Eigen::Vector3f k = Eigen::Vector3f(axis.x, axis.y, axis.z).normalized();
  multiplyInPlace<3>(Eigen::AngleAxisf(angle, k).toRotationMatrix(), asEigen(points));
}

void glmSlerp(std::span<const glm::quat> q0, std::span<const glm::quat> q1,
              std::span<const float> t, std::span<glm::quat> out) {
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = glm::slerp(q0[i], q1[i], t[i]);
}

void eigenSlerp(std::span<const glm::quat> q0, std::span<const glm::quat> q1,
                std::span<const float> t, std::span<glm::quat> out) {
  for (std::size_t i = 0; i < out.size(); ++i) {
    Eigen::Map<Eigen::Quaternionf>(&out[i].x) = asEigen(q0[i]).slerp(t[i], asEigen(q1[i]));
  }
}

}  // namespace bench::VKROT_PEERS_NAMESPACE
