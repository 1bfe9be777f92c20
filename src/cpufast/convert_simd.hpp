// The SIMD loops of the CPU fast path's conversions (cpufast/convert_simd.cpp, Highway per target):
// quaternion -> matrix, matrix -> quaternion, quaternion -> Euler angles (and the gimbal-lock
// flags) and Euler angles -> quaternion. Each takes the scalar reference's method
// (vkrot/reference_convert.hpp) with fewer operations (one normalisation, reciprocals for
// repeated divisions, an atan2 with one division, float sines and cosines), so the results are
// not the reference's bits but within the bounds vkrot/convert.hpp states of the exact values,
// with the reference's gimbal-lock decisions except within a rounding of the threshold; the bits
// do not depend on the thread count, the split, the output's alignment or the SIMD target.
#pragma once

#include <cstddef>

#include "../../shaders/interface.h"  // vkrot_cpufast does not see the shaders directory
#include "cpufast/thread_pool.hpp"

namespace vkrot::cpufast {

// Converts elements [0, n) of `in` (p.from) into `out` (p.to) on the pool when a SIMD loop
// covers the pair and options of p, and returns whether it did (false: nothing was written).
// Large outputs are written with non-temporal stores.
bool convertRotationsSimd(ThreadPool& pool, const iface::ConvertParams& p, const float* in, void* out,
                          std::size_t n);

}  // namespace vkrot::cpufast
