// The self-test's rows for the Engine kernels: each run through the public API on the Vulkan
// device, on fixed seeds plus edge cases, against a long-double reference.
#pragma once

#include <vector>

#include "selftest/selftest.hpp"
#include "vkrot/engine.hpp"

namespace vkrot::selftest {

// One row per kernel (rotate_quat, ..., deskew): its error in the unit of its bound.
std::vector<Row> kernelRows(Engine& engine, bool quick);
// The rotation-maths kernels: conversions, element-wise operations, trajectories, reductions.
std::vector<Row> mathsKernelRows(Engine& engine, bool quick);

}  // namespace vkrot::selftest
