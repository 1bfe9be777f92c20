// Batched rotation conversions and element-wise quaternion operations on arrays (the Engine
// methods in engine.hpp): the formats, their memory layouts, conventions and error bounds.
#pragma once

namespace vkrot {}  // namespace vkrot
