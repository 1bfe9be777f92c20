// The batched conversions on the CPU: one element of convert_rotation / quat_pair (the formulas
// of shaders/quat_convert.glsl through vkrot/reference_convert.hpp, in float), and the CPU fast
// path's loops over the thread pool.
#pragma once

#include <cstddef>
#include <cstdint>

#include "cpufast/thread_pool.hpp"
#include "../../shaders/interface.h"  // vkrot_cpufast does not see the shaders directory
#include "vkrot/reference_convert.hpp"

namespace vkrot::cpufast {

// Element i of convert_rotation with parameters p: reads `in` (p.from), writes `out` (p.to;
// uint32 flags for kRotGimbalFlag).
void convertElement(const iface::ConvertParams& p, const float* in, void* out, std::size_t i);
// Element i of quat_pair with operation op.
void pairElement(std::uint32_t op, const float* a, const float* b, float* out, std::size_t i);

// Elements [0, n) of each, on the pool.
void convertRotations(ThreadPool& pool, const iface::ConvertParams& p, const float* in, void* out, std::size_t n);
void quatPair(ThreadPool& pool, std::uint32_t op, const float* a, const float* b, float* out, std::size_t n);

}  // namespace vkrot::cpufast
