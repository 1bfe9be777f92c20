// The CPU fast path of smooth interpolation along a trajectory (vkrot/reference_spline.hpp's
// formulas): large calls split over the thread pool.
#pragma once

#include <cstddef>
#include <cstdint>

#include <glm/gtc/quaternion.hpp>

#include "cpufast/thread_pool.hpp"

namespace vkrot::cpufast {

// Which of the spline's outputs a call writes.
enum class SplineOutput {
  Rotation,      // glm::quat per query
  Velocity,      // glm::vec3 per query
  Acceleration,  // glm::vec3 per query
};

// out[i] = the spline on a ref::makeSplineTable table at t[i]: ref::rotationSpline per query
// (the reference's bits; the per-query work is a binary search, a cubic and a few crosses, and
// the output is 12-16 bytes, so the pool over scalar code is what the call costs), each element
// on its own. t must not contain NaN (the engine rejects it).
void rotationSpline(ThreadPool& pool, const float* table, std::uint32_t keyCount, const float* t, void* out,
                    SplineOutput what, std::size_t n);

// out[i] = squad on a ref::makeSquadTable table at t[i]: per block of queries the clamp, segment
// search and fraction in scalar code, then the block's three slerps (the two fixed arcs and the
// final direct one) with slerpEach's vectorised formula. Bounds of ref::squadKeyframes.
void squadKeyframes(ThreadPool& pool, const float* table, std::uint32_t keyCount, const float* t, glm::quat* out,
                    std::size_t n);

}  // namespace vkrot::cpufast
