// The CPU fast path of interpolation along a trajectory (vkrot/reference_trajectory.hpp's
// formulas): large calls split over the thread pool, the slerps vectorised.
#pragma once

#include <cstddef>
#include <cstdint>

#include <glm/gtc/quaternion.hpp>

#include "cpufast/thread_pool.hpp"

namespace vkrot::cpufast {

// out[i] = keyframe slerp at t[i] on a ref::KeyframeTable (`table`: its data, keyCount keys):
// per block of queries, the clamp, segment search and fraction of ref::keyframeSlerp in scalar
// code, then the block's slerps with slerpEach's vectorised formula (the segment's endpoints,
// already on the shortest path). Bounds of ref::keyframeSlerp; each element on its own (no
// dependence on order, threads or block). t must not contain NaN (the engine rejects it).
void keyframeSlerp(ThreadPool& pool, const float* table, std::uint32_t keyCount, const float* t,
                   glm::quat* out, std::size_t n);

}  // namespace vkrot::cpufast
