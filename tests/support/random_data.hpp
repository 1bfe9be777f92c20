// Seeded random inputs for the tests: points with magnitudes spread over many decades, rotations
// uniform over SO(3), non-unit quaternions, slerp pairs at chosen angles.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "vkrot/reference.hpp"

namespace vkrot::test {

class RandomData {
 public:
  explicit RandomData(std::uint64_t seed) : rng_(seed) {}

  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng_); }
  double logUniform(double lo, double hi) { return std::exp(uniform(std::log(lo), std::log(hi))); }

  glm::dvec3 direction() {
    std::normal_distribution<double> n;
    glm::dvec3 v;
    do v = {n(rng_), n(rng_), n(rng_)};
    while (glm::length(v) < 1e-6);
    return glm::normalize(v);
  }

  // A point with |p| log-uniform in [lo, hi].
  glm::vec3 point(double lo = 1e-3, double hi = 1e3) { return glm::vec3(direction() * logUniform(lo, hi)); }

  // A rotation uniform over SO(3), as a unit quaternion (to float rounding).
  glm::quat unitQuat() {
    std::normal_distribution<double> n;
    glm::dvec4 v;
    do v = {n(rng_), n(rng_), n(rng_), n(rng_)};
    while (glm::length(v) < 1e-6);
    v = glm::normalize(v);
    return ref::quatFromXyzw<float>(float(v.x), float(v.y), float(v.z), float(v.w));
  }

  // A uniform rotation scaled to a norm log-uniform in [lo, hi].
  glm::quat quat(double lo, double hi) {
    const float s = float(logUniform(lo, hi));
    const glm::quat u = unitQuat();
    return ref::quatFromXyzw<float>(u.x * s, u.y * s, u.z * s, u.w * s);
  }

  // q0 and a q1 whose rotation differs from q0's by an angle log-uniform in [lo, hi] radians,
  // with q1's sign random (so the shortest-path flip is exercised).
  std::pair<glm::quat, glm::quat> slerpPair(double lo, double hi) {
    const glm::quat q0 = unitQuat();
    const glm::dvec3 axis = direction();
    const double angle = logUniform(lo, hi);
    const glm::dquat r = ref::fromAxisAngle<double>(axis, angle);
    const glm::dquat d0 = ref::quatFromXyzw<double>(q0.x, q0.y, q0.z, q0.w);
    glm::dquat d1 = ref::multiply(d0, r);
    if (uniform(0, 1) < 0.5) d1 = -d1;
    return {q0, ref::quatFromXyzw<float>(float(d1.x), float(d1.y), float(d1.z), float(d1.w))};
  }

  std::mt19937_64& engine() { return rng_; }

 private:
  std::mt19937_64 rng_;
};

// A point of the layout P: glm::vec3 (packed xyz) or glm::vec4 (xyzw, with w).
template <class P>
P makePoint(const glm::vec3& v, float w) {
  if constexpr (sizeof(P) == sizeof(glm::vec3)) {
    (void)w;
    return v;
  } else {
    return P(v, w);
  }
}

// n random points, |p| log-uniform in [lo, hi], w uniform in [-10, 10].
template <class P>
std::vector<P> randomPoints(RandomData& rnd, std::size_t n, double lo = 1e-3, double hi = 1e3) {
  std::vector<P> points(n);
  for (auto& p : points) p = makePoint<P>(rnd.point(lo, hi), float(rnd.uniform(-10, 10)));
  return points;
}

// Points that stress the formulas: zero, axes, tiny and huge magnitudes.
template <class P>
std::vector<P> specialPoints() {
  std::vector<P> points;
  for (float s : {0.0f, 1.0f, -1.0f, 1e-30f, 1e30f, 3.5e-3f, 7.25e5f}) {
    points.push_back(makePoint<P>({s, 0, 0}, 1));
    points.push_back(makePoint<P>({0, s, 0}, 2));
    points.push_back(makePoint<P>({0, 0, s}, 3));
    points.push_back(makePoint<P>({s, -s, s}, 4));
  }
  return points;
}

}  // namespace vkrot::test
