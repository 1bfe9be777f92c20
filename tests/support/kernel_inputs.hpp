// Seeded inputs for every kernel, n elements each: points in both layouts, axis-angles,
// quaternions of any norm, interpolation parameters in [-0.5, 1.5] and one unit quaternion.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "support/random_data.hpp"

namespace vkrot::test {

// Inputs for every kernel, n elements each.
struct Inputs {
  std::vector<glm::vec3> p3;
  std::vector<glm::vec4> p4, aa;
  std::vector<glm::quat> qa, qb;
  std::vector<float> t;
  glm::quat r;

  Inputs(std::size_t n, std::uint64_t seed) : p3(n), p4(n), aa(n), qa(n), qb(n), t(n) {
    RandomData rnd(seed);
    for (std::size_t i = 0; i < n; ++i) {
      p3[i] = rnd.point();
      p4[i] = glm::vec4(rnd.point(), float(i));
      aa[i] = glm::vec4(glm::vec3(rnd.direction()), float(rnd.uniform(-3, 3)));
      qa[i] = rnd.quat(0.5, 2);
      qb[i] = rnd.quat(0.5, 2);
      t[i] = float(rnd.uniform(-0.5, 1.5));
    }
    r = rnd.unitQuat();
  }
};

}  // namespace vkrot::test
