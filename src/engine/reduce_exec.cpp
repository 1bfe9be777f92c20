// The rotation maths' reductions (mean rotation, alignment) on the CPU reference and the CPU fast path.
#include "engine/maths_exec.hpp"

namespace vkrot::engine {

bool runReduceReference(const gpu::Dispatch&) { return false; }
bool runReduceFast(cpufast::ThreadPool&, const gpu::Dispatch&) { return false; }

}  // namespace vkrot::engine
