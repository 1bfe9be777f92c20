// The rotation maths' interpolation along a trajectory on the CPU reference and the CPU fast path.
#include "engine/maths_exec.hpp"

namespace vkrot::engine {

bool runTrajectoryReference(const gpu::Dispatch&) { return false; }
bool runTrajectoryFast(cpufast::ThreadPool&, const gpu::Dispatch&) { return false; }

}  // namespace vkrot::engine
