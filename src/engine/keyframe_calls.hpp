// What the keyframe calls (trajectory.cpp: keyframe slerp, de-skew; spline.cpp: the rotation
// spline, squad) share: the keyframe and query checks with their messages, and the dispatch of a
// kernel that reads a keyframe table.
#pragma once

#include <cstdint>
#include <span>
#include <string>

#include <glm/gtc/quaternion.hpp>

#include "engine/engine_impl.hpp"
#include "vkrot/reference_spline.hpp"
#include "vkrot/reference_trajectory.hpp"

namespace vkrot::engine {

// v with 17 significant digits.
std::string number(double v);

// The checks on K keyframes, before any table is built: as many times as rotations, 2 <= K <=
// 2^24, times finite and strictly increasing, rotations non-zero and finite; and a finite
// options.timeOrigin. `call` starts each message.
void checkKeyframes(const char* call, std::span<const double> keyTimes, std::span<const glm::dquat> keyRotations,
                    const KeyframeOptions& options);

// The checks once the table is built: its keyframe times distinct and finite in float
// relative to the origin; no NaN query time; with OutOfRange::Error, every query inside
// [keyTimes[0], keyTimes[K-1]] (checked in double), the first outside named by its index.
void checkTableAndQueries(const char* call, const ref::KeyframeTable& table, std::span<const double> keyTimes,
                          std::span<const float> times, const KeyframeOptions& options);

// The spline of the keyframes for `call`: options.solvedSpline after checking that it was
// solved for these keyframes (its times equal keyTimes, its rotations the normalised
// keyRotations up to sign, its arrays of the right sizes, converged), or else the solve, kept in
// `storage`; either way Error(InvalidArgument) when the solve did not converge.
const ref::RotationSplineSolution& splineFor(const char* call, std::span<const double> keyTimes,
                                             std::span<const glm::dquat> keyRotations, const KeyframeOptions& options,
                                             ref::RotationSplineSolution& storage);

// Runs a Dispatch whose binding `tableBinding` is a keyframe table (the other inputs and the
// output per element). The CPU backends read the table through its pointer. The Vulkan runtime
// binds every array per element, so there the table travels as the leading bytes of a
// per-element array of `stride` floats per element, in pieces of at most 64 Ki elements: small
// enough that the runtime never splits a piece further (its chunks are >= 64 Ki elements at the
// limits Vulkan guarantees; chunkElements is asked too), so each piece's table starts at its
// element 0 (and a batched small call's at its own first element: KeyframeSlerpParams).
void runTableDispatch(Engine::Impl& impl, gpu::Dispatch d, const ref::KeyframeTable& table,
                      std::uint32_t tableBinding);

}  // namespace vkrot::engine
