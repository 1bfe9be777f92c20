#include "peers.hpp"

#include <algorithm>
#include <cmath>
#include <thread>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include <Eigen/Geometry>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>

namespace bench::peers {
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

void streamScale(float* p, std::size_t n, float k) {
  std::size_t i = 0;
#if defined(__SSE2__)
  const __m128 kk = _mm_set1_ps(k);
  for (; i + 16 <= n; i += 16) {
    const __m128 a = _mm_mul_ps(_mm_loadu_ps(p + i), kk);
    const __m128 b = _mm_mul_ps(_mm_loadu_ps(p + i + 4), kk);
    const __m128 c = _mm_mul_ps(_mm_loadu_ps(p + i + 8), kk);
    const __m128 d = _mm_mul_ps(_mm_loadu_ps(p + i + 12), kk);
    _mm_storeu_ps(p + i, a);
    _mm_storeu_ps(p + i + 4, b);
    _mm_storeu_ps(p + i + 8, c);
    _mm_storeu_ps(p + i + 12, d);
  }
#endif
  for (; i < n; ++i) p[i] *= k;
}

void streamScaleThreads(float* p, std::size_t n, float k, unsigned threads, int passes) {
  threads = std::max(1u, threads);
  if (threads == 1) {
    for (int r = 0; r < passes; ++r) streamScale(p, n, k);
    return;
  }
  // Slices start on 64-byte boundaries so that no cache line is shared between threads.
  const std::size_t per = ((n + threads - 1) / threads + 15) / 16 * 16;
  std::vector<std::thread> pool;
  for (unsigned t = 0; t < threads; ++t) {
    const std::size_t begin = std::min(n, t * per);
    const std::size_t end = std::min(n, begin + per);
    pool.emplace_back([=] {
      for (int r = 0; r < passes; ++r) streamScale(p + begin, end - begin, k);
    });
  }
  for (auto& th : pool) th.join();
}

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

}  // namespace bench::peers
