// The rotation maths' batched conversions and element-wise operations on the CPU reference and the CPU fast path.
#include "engine/maths_exec.hpp"

namespace vkrot::engine {

bool runConvertReference(const gpu::Dispatch&) { return false; }
bool runConvertFast(cpufast::ThreadPool&, const gpu::Dispatch&) { return false; }

}  // namespace vkrot::engine
