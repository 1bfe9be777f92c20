// The SIMD loops of the CPU fast path's conversions (cpufast/convert_simd.cpp, Highway per target):
// quaternion -> matrix, matrix -> quaternion, quaternion -> Euler angles (and the gimbal-lock
// flags) and Euler angles -> quaternion. Each repeats the float operations of the scalar element
// (cpufast::convertElement) lane by lane, so the results are the reference's bits, except
// Euler -> quaternion, whose sines and cosines are float polynomials (convert-inl.h's
// SinCosHalfTurn, about 1 ULP) rather than the C library's.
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
