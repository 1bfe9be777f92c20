// Random keyframe tracks for the trajectory tests: K keyframes from `start`, gaps log-uniform
// in [minGap, maxGap], rotations a random walk of steps up to maxStep rad, each keyframe with a
// random sign (so the shortest-path flip is exercised) and a length in [0.5, 2] (non-unit).
#pragma once

#include <cstddef>
#include <vector>

#include <glm/gtc/quaternion.hpp>

#include "support/random_data.hpp"
#include "vkrot/reference.hpp"

namespace vkrot::test {

struct Track {
  std::vector<double> times;
  std::vector<glm::dquat> rotations;
};

inline Track randomTrack(RandomData& rng, std::size_t k, double start, double minGap, double maxGap,
                         double maxStep) {
  Track tr;
  double t = start;
  const glm::quat u = rng.unitQuat();
  glm::dquat q = ref::quatFromXyzw<double>(u.x, u.y, u.z, u.w);
  for (std::size_t i = 0; i < k; ++i) {
    tr.times.push_back(t);
    const double s = rng.uniform(0.5, 2.0) * (rng.uniform(0, 1) < 0.5 ? -1.0 : 1.0);
    tr.rotations.push_back(ref::quatFromXyzw<double>(q.x * s, q.y * s, q.z * s, q.w * s));
    t += rng.logUniform(minGap, maxGap);
    q = glm::normalize(ref::fromAxisAngle<double>(rng.direction(), rng.uniform(0, maxStep)) * q);
  }
  return tr;
}

}  // namespace vkrot::test
