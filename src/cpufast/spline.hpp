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

// out[i] = the spline on a ref::makeSplineTable table at t[i] (spline_simd.cpp): a SIMD kernel
// doing per vector of queries the clamp, splineSegment's binary search with gathers, the
// fraction and the cubic v(u) with the reference's bits, then only the output asked for (the
// rotation q_s exp(v) normalised, the angular velocity J(v) v' or the acceleration), with
// math-inl.h's sin/cos (<= 0.51 ULP) for the C library's and a reciprocal in the
// normalisation: not the reference's bits, within its bounds (engine.hpp's rotationSpline:
// sphere angle <= 2e-6 rad, velocity <= 2e-6 W, acceleration <= 2e-6 (W^2 + G); the measured
// maxima in tests/cpufast_spline_test.cpp). Each element on its own (no dependence on threads,
// split or SIMD position). t must not contain NaN (the engine rejects it).
void rotationSpline(ThreadPool& pool, const float* table, std::uint32_t keyCount, const float* t, void* out,
                    SplineOutput what, std::size_t n);

// De-skew with the spline (deskew_keyframes with iface::kFlagDeskewSpline, ref::deskewSpline's
// formulas) on a ref::makeSplinePoseTable table: per vector of points the rotation of
// rotationSpline above (the same kernel code) applied by rotateUnit's formula, then
// T_s + u dT_s unless rotateOnly; `stride` 3 (packed xyz) or 4 (xyzw, w copied); in == out
// allowed. Not the reference's bits (the rotation's), within its bounds. t must not contain NaN.
void deskewSpline(ThreadPool& pool, const float* table, std::uint32_t keyCount, const float* t, const float* in,
                  float* out, std::size_t n, std::uint32_t stride, bool rotateOnly);

// out[i] = squad on a ref::makeSquadTable table at t[i]: per block of queries the clamp, segment
// search and fraction in scalar code, then the block's three slerps (the two fixed arcs and the
// final direct one) with slerpEach's vectorised formula. Bounds of ref::squadKeyframes.
void squadKeyframes(ThreadPool& pool, const float* table, std::uint32_t keyCount, const float* t, glm::quat* out,
                    std::size_t n);

}  // namespace vkrot::cpufast
