// vkrot_bench --spline: the rotation spline (Engine::rotationSpline, SciPy RotationSpline's
// definition) with 32 keyframes at N query times in random order, on CpuFast (rotations alone,
// and all three outputs) against the scalar reference loop (ref::rotationSpline per query, what
// the CPU fast path ran before its SIMD kernel) on 1 and on all threads, measured in one run.
#pragma once

#include <string>
#include <vector>

namespace bench {

// Runs the rows (args: --quick, --sizes N with a K/M suffix); returns the exit code (1 when a
// CpuFast result is not within the spline's bound of the reference's).
int runSplineRows(const std::vector<std::string>& args);

}  // namespace bench
