// The memory-bandwidth yardstick of the CPU fast path: a plain streaming read + write over a
// buffer, in place, on a ThreadPool, in the same chunks and with the same SIMD target as the
// kernels. Meant for benchmarks ("what fraction of the machine's bandwidth does a kernel
// reach"), e.g. bench/cpufast_probe.cpp.
#pragma once

#include <cstddef>

#include "cpufast/thread_pool.hpp"

namespace vkrot::cpufast {

// data[i] *= factor for i in [0, n), vectorised, on all of pool's threads (calls below
// kParallelThreshold stay on the caller, like the kernels). With factor == 1 the data are
// unchanged but every byte is still read and written: 8 * n bytes of traffic.
void streamInPlace(ThreadPool& pool, float* data, std::size_t n, float factor = 1.0f);

struct Bandwidth {
  double bytesPerSecond;  // (read + written bytes) / seconds, best of the repeats
  double seconds;         // the best pass
};

// Allocates `bytes` (rounded down to whole floats), touches it, then times `repeats` passes of
// streamInPlace and reports the fastest.
Bandwidth measureInPlaceBandwidth(ThreadPool& pool, std::size_t bytes, int repeats = 5);

}  // namespace vkrot::cpufast
