// Interpolation along a trajectory: keyframe slerp, the cubic rotation spline, squad, and de-skew
// with K keyframe poses (the Engine methods in engine.hpp).
#pragma once

namespace vkrot {}  // namespace vkrot
