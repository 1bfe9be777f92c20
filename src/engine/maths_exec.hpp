// The CPU reference's and the CPU fast path's side of the rotation-maths kernels (conversions,
// trajectories, reductions): backends.cpp hands every Dispatch whose kernel is not one of the
// point and quaternion kernels to these. Each group's function returns false when d.kernel is
// not one of its own.
#pragma once

#include "cpufast/thread_pool.hpp"
#include "gpu/runtime.hpp"

namespace vkrot::engine {

// Runs d on the scalar reference (Backend::Cpu) / the SIMD fast path (Backend::CpuFast) when its
// kernel is in one of the rotation-maths groups; false otherwise.
bool runMathsReference(const gpu::Dispatch& d);
bool runMathsFast(cpufast::ThreadPool& pool, const gpu::Dispatch& d);

// One group each (convert_exec.cpp, trajectory_exec.cpp, reduce_exec.cpp).
bool runConvertReference(const gpu::Dispatch& d);
bool runConvertFast(cpufast::ThreadPool& pool, const gpu::Dispatch& d);
bool runTrajectoryReference(const gpu::Dispatch& d);
bool runTrajectoryFast(cpufast::ThreadPool& pool, const gpu::Dispatch& d);
bool runReduceReference(const gpu::Dispatch& d);
bool runReduceFast(cpufast::ThreadPool& pool, const gpu::Dispatch& d);

inline bool runMathsReference(const gpu::Dispatch& d) {
  return runConvertReference(d) || runTrajectoryReference(d) || runReduceReference(d);
}
inline bool runMathsFast(cpufast::ThreadPool& pool, const gpu::Dispatch& d) {
  return runConvertFast(pool, d) || runTrajectoryFast(pool, d) || runReduceFast(pool, d);
}

}  // namespace vkrot::engine
