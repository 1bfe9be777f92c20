// vkrot's documented float32 error bounds, in one place: the engine's contract (engine.hpp),
// the CLI's --check, the tests and the README all take them from here.
//
// Each bound is measured against the same float inputs evaluated in double (or long double),
// with quaternions normalised in double; eps = FLT_EPSILON (2^-23).
#pragma once

#include <cfloat>

#include "vkrot/export.hpp"

VKROT_API_BEGIN
namespace vkrot::bounds {

// rotate, Rodrigues, per-point rotate: |p' - R p| <= kRotateEps * eps * |p|.
inline constexpr double kRotateEps = 8.0;
// slerp: angle to the exact slerp <= kSlerpAngle radians (t in [-0.5, 1.5], direct arcs up to
// pi/2; the CLI scales it beyond), and | |q| - 1 | <= kSlerpNormEps * eps.
inline constexpr double kSlerpAngle = 4e-7;
inline constexpr double kSlerpNormEps = 4.0;
// transform (rigid): |p' - (R p + t)| <= kRotateEps eps |p| + kRigidTranslationEps eps |t|.
inline constexpr double kRigidTranslationEps = 1.0;
// transformInterpolated (de-skew), tau in [-0.5, 1.5]:
//   <= (kDeskewRotation + (kRotateEps + 0.5) eps) |p| + 1.5 eps |t0| + 2 eps |tau| |t1 - t0|;
//   rotate only: <= (kDeskewRotation + kRotateEps eps) |p|.
// kDeskewRotation is twice kSlerpAngle: a sphere angle of a is a 3-D rotation of 2a.
inline constexpr double kDeskewRotation = 2 * kSlerpAngle;
// The rotation spline (Engine::rotationSpline): sphere angle to the exact spline <= kSplineAngle.
inline constexpr double kSplineAngle = 2e-6;
// De-skew along keyframe poses with KeyframeRotation::Spline: as the slerp form with
// kDeskewSplineRotation (the spline's sphere angle as a 3-D rotation) for kDeskewRotation.
inline constexpr double kDeskewSplineRotation = 2 * kSplineAngle;

inline constexpr double kEps = FLT_EPSILON;

}  // namespace vkrot::bounds

VKROT_API_END
