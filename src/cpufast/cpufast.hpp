// vkrot's CPU fast path: every engine kernel as a SIMD loop (Highway, with run-time dispatch to
// the best of AVX-512 (Highway's AVX3), AVX2, SSE4, SSSE3 and the x86-64 baseline (Highway's
// SCALAR with GCC < 12.3, else EMU128) on the running CPU) and large calls split over a
// persistent thread pool. No Vulkan.
//
// The formulas are the scalar reference's (src/cpu/reference.cpp), operation for operation, with
// no FMA contraction (-ffp-contract=off) and no approximate reciprocals, so that:
//   * rotateUnit, transformRigid, rotateEach, rodrigues, composeEach and composeRight give the
//     very bits of the float reference (vkrot::ref, Backend::Cpu); deskew applies its rotations
//     with the reference's bits, the rotations being slerpArc's;
//   * rodriguesEach, slerpEach and slerpArc replace the C library's sin/cos by polynomials
//     (rodriguesEach: reduction and series in double, <= 0.51 ULP; slerp: a float series for
//     |x| <= pi/2, <= 2.04 ULP, the double path beyond), the slerp angle's atan2 is quat.glsl's
//     polynomial with one division instead of two, and slerp's weights are sin(u Omega)/Omega
//     and sin(t Omega)/Omega: the reference's common factor 1/sinc(Omega) is left to the final
//     normalisation. They stay within the reference's bounds (rotate <= 8 FLT_EPSILON |p|;
//     slerp angle <= 4e-7 rad, | |q| - 1 | <= 4 FLT_EPSILON); tests/cpufast_test.cpp prints the
//     measured maxima;
//   * every element is computed on its own: results do not depend on the thread count, on where
//     a call is split, on an element's position in a SIMD vector, or on the dispatch target.
// Arguments are not validated here (the engine does that): in == out is allowed (in place),
// any other overlap is not; quaternions are x, y, z, w; points have `stride` floats (3 packed
// xyz, 4 xyzw with w copied through).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "cpufast/thread_pool.hpp"
#include "vkrot/reference.hpp"

namespace vkrot::cpufast {

// p' = rotateUnit(unit, p) for every point (unit: a unit quaternion, normalised by the caller).
void rotateUnit(ThreadPool& pool, const glm::quat& unit, const float* in, float* out, std::size_t n,
                std::uint32_t stride);
// p' = transformRigid(unit, t, p) = rotateUnit(unit, p) + t for every point.
void transformRigid(ThreadPool& pool, const glm::quat& unit, const glm::vec3& t, const float* in,
                    float* out, std::size_t n, std::uint32_t stride);
// De-skew: p' = rotateUnit(q_i, p) + (t0 + tau[i] dt), q_i the slerp on `arc` at tau[i] (the
// fast slerpArc below); rotateOnly leaves out the translation (ref::deskewPoint / deskewRotate,
// with the fast path's slerp).
void deskew(ThreadPool& pool, const ref::SlerpArc<float>& arc, const glm::vec3& t0,
            const glm::vec3& dt, const float* tau, bool rotateOnly, const float* in, float* out,
            std::size_t n, std::uint32_t stride);
// p'[i] = rotate(q[i], p[i]): rotation by q[i]/|q[i]|; a zero or non-finite q[i] gives NaN.
void rotateEach(ThreadPool& pool, const glm::quat* q, const float* in, float* out, std::size_t n,
                std::uint32_t stride);
// Rodrigues with a unit axis k, c = cos, s = sin, omc = 1 - cos of the angle.
void rodrigues(ThreadPool& pool, const glm::vec3& k, float c, float s, float omc, const float* in,
               float* out, std::size_t n, std::uint32_t stride);
// Rodrigues by axisAngle[i] = (axis of any length, angle in radians); a zero axis leaves the
// point unchanged when the angle is 0 and gives NaN otherwise.
void rodriguesEach(ThreadPool& pool, const glm::vec4* axisAngle, const float* in, float* out,
                   std::size_t n, std::uint32_t stride);
// out[i] = slerp(q0[i], q1[i], t[i]); out may be q0 or q1.
void slerpEach(ThreadPool& pool, const glm::quat* q0, const glm::quat* q1, const float* t,
               glm::quat* out, std::size_t n, ref::SlerpPath path);
// out[i] = slerpOnArc(arc, t[i]).
void slerpArc(ThreadPool& pool, const ref::SlerpArc<float>& arc, const float* t, glm::quat* out,
              std::size_t n);
// The same for a range small enough for one thread, on the calling thread.
void slerpArcSerial(const ref::SlerpArc<float>& arc, const float* t, glm::quat* out, std::size_t n);
// out[i] = a[i]·b[i]; out may be a or b.
void composeEach(ThreadPool& pool, const glm::quat* a, const glm::quat* b, glm::quat* out,
                 std::size_t n);
// out[i] = a[i]·b; out may be a.
void composeRight(ThreadPool& pool, const glm::quat* a, const glm::quat& b, glm::quat* out,
                  std::size_t n);

// The Highway target the kernels dispatch to now: "AVX3", "AVX2", "SSE4", "SSSE3", "SCALAR"
// (hwy::TargetName), and the instruction set it stands for: "AVX-512", "AVX2", "SSE4", "SSSE3",
// "scalar SSE2".
const char* targetName();
const char* instructionSet();

// The Highway targets this library was compiled for (HWY_TARGETS: a bit per target; on x86
// AVX3, AVX2, SSE4, SSSE3 and the baseline, SCALAR or EMU128), whatever the CPU runs.
std::int64_t compiledTargets();

// The target each kernel file's dispatch table calls now (hwy::SetSupportedTargetsForTest
// re-chooses them all; tests assert that each one followed).
struct DispatchedTargets {
  std::int64_t point;   // point_kernels.cpp (rotate, Rodrigues, transform, de-skew)
  std::int64_t quat;    // quat_kernels.cpp (slerp, compose)
  std::int64_t stream;  // bandwidth.cpp (the in-place stream)
  std::int64_t spline;  // spline_simd.cpp (the rotation spline)
};
DispatchedTargets dispatchedTargets();

namespace detail {
// The dispatch tables of quat_kernels.cpp, bandwidth.cpp and spline_simd.cpp (for dispatchedTargets()).
std::int64_t quatKernelsTarget();
std::int64_t streamTarget();
std::int64_t splineKernelsTarget();
}  // namespace detail

}  // namespace vkrot::cpufast
