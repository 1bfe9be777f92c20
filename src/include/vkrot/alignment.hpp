// Reductions on arrays: the weighted mean rotation, align_vectors (Kabsch) and rigid alignment
// with known correspondences (Umeyama) (the Engine methods in engine.hpp).
#pragma once

namespace vkrot {}  // namespace vkrot
