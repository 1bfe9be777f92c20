// The CPU reference's and the CPU fast path's side of the smooth-interpolation kernels
// (rotation_spline, squad_keyframes): trajectory_exec.cpp hands them every Dispatch that is not
// one of its own. Each returns false when d.kernel is not one of these.
#pragma once

#include "cpufast/thread_pool.hpp"
#include "gpu/runtime.hpp"

namespace vkrot::engine {

bool runSplineReference(const gpu::Dispatch& d);
bool runSplineFast(cpufast::ThreadPool& pool, const gpu::Dispatch& d);

}  // namespace vkrot::engine
