// The self-test's rows for the Engine kernels: each run through the public API on the Vulkan
// device, on fixed seeds plus edge cases, against a long-double reference.
#pragma once

#include <cstddef>
#include <functional>
#include <vector>

#include "selftest/selftest.hpp"
#include "vkrot/engine.hpp"

namespace vkrot::selftest {

// A kernel row: runs `call` once (creating the pipeline), then three more times, keeping the
// fastest as the row's seconds.
Row timedRow(const char* name, const char* unit, double bound, std::size_t cases, const std::function<void()>& call);

// One row per kernel (rotate_quat, ..., deskew): its error in the unit of its bound.
std::vector<Row> kernelRows(Engine& engine, bool quick);
// The rotation-maths kernels: conversions, element-wise operations, trajectories, reductions.
std::vector<Row> mathsKernelRows(Engine& engine, bool quick);

}  // namespace vkrot::selftest
