// The pose table of deskew_keyframes, shared by its slerp form (makePoseTable, trajectory.cpp)
// and its spline form (makeSplinePoseTable, spline.cpp).
#pragma once

#include <span>

#include <glm/glm.hpp>

#include "vkrot/reference_trajectory.hpp"

namespace vkrot::ref::detail {

// `rotations` (a table of kSegmentFloats per segment: makeKeyframeTable's or makeSplineTable's)
// with each segment widened to kPoseSegmentFloats: its 16 floats, then T_i (3), 0 and
// dT_i = T_(i+1) - T_i (3, from double), 0. The head (the times) is copied as it is.
KeyframeTable withTranslations(const KeyframeTable& rotations, std::span<const glm::dvec3> translations);

}  // namespace vkrot::ref::detail
