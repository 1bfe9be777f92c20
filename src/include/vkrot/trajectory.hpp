// Interpolation along a trajectory: keyframe slerp, the cubic rotation spline, squad, and de-skew
// with K keyframe poses (the Engine methods in engine.hpp).
//
// Conventions: keyframe times are double, strictly increasing, in any unit (seconds, ns); a
// query time is a float offset from KeyframeOptions::timeOrigin in the same unit (so absolute
// times such as Unix seconds keep their precision: pass the first keyframe's time as origin).
// Keyframe rotations are glm::dquat (x, y, z, w in memory; any non-zero length, normalised in
// double). Results are unit glm::quat.
#pragma once

#include "vkrot/export.hpp"

VKROT_API_BEGIN
namespace vkrot {

namespace ref {
struct RotationSplineSolution;  // vkrot/reference_spline.hpp
}

// What a query time outside [first keyframe time, last keyframe time] does.
enum class OutOfRange {
  Error,  // Error(InvalidArgument) naming the first such query (its index and time)
  Clamp,  // the time is clamped: the first or last keyframe's rotation (SciPy has no clamp)
};

// How a de-skew along keyframe poses interpolates the rotation (KeyframeOptions::rotation).
enum class KeyframeRotation {
  Slerp,   // the shortest-path slerp between the two keyframes around t (SciPy Slerp)
  Spline,  // the C2 cubic rotation spline through all the keyframes (SciPy RotationSpline,
           // vkrot/spline.hpp), as Engine::rotationSpline evaluates it
};

// Options of Engine::slerpKeyframes, rotationSpline, squadKeyframes and of the keyframe form of
// transformInterpolated.
struct KeyframeOptions {
  OutOfRange outside = OutOfRange::Error;
  // Query i is at time timeOrigin + times[i]; the keyframe times are taken relative to it in
  // double and rounded to float once.
  double timeOrigin = 0.0;
  // Read by the de-skew only (Engine::transformInterpolated with keyframe poses and
  // transformInterpolatedDoublePoints); the rotation calls name their interpolation themselves.
  // The translation is linear in time either way.
  KeyframeRotation rotation = KeyframeRotation::Slerp;
  // The spline already solved for these keyframes (ref::solveRotationSpline(keyTimes,
  // keyRotations), converged), for callers that make many calls on the same keyframes (the
  // point-cloud job's chunks and time windows): the engine then skips its own solve, which is
  // the same deterministic computation, so results are unchanged. Read by rotationSpline and the
  // spline de-skew; checked in O(K): its times must equal keyTimes and its unit keyframes those of
  // keyRotations (ref::chainHemispheres) up to sign, exactly (else Error(InvalidArgument)). Read while the
  // call is made (the async forms too, before they return), not kept.
  const ref::RotationSplineSolution* solvedSpline = nullptr;
};

}  // namespace vkrot

VKROT_API_END
