// What vkrot is measured against: the memory-bandwidth limit and the CPU loops a user would
// write with glm or Eigen. Each function is one whole pass over the data, compiled in its own
// translation unit with the project's flags, so what is timed is the loop as a user's build gets
// it; the glm and Eigen loops also built for this machine (bench::peers_native). Points are
// updated in place (as vkrot::Engine::rotate(q, points) does); quaternions are stored x, y, z,
// w, the memory order of glm::quat and Eigen::Quaternionf alike.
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

#include "peer_loops.hpp"  // the glm and Eigen loops, with the project's flags

}  // namespace bench::peers

// The same glm and Eigen loops compiled with -O3 -march=native (peers_native.cpp, a shared
// library of its own with hidden symbols, so that no inline glm or Eigen function is shared
// with the portable build): what a user who builds for this machine gets.
#pragma GCC visibility push(default)  // the library's only exported symbols
namespace bench::peers_native {

#include "peer_loops.hpp"

}  // namespace bench::peers_native
#pragma GCC visibility pop
