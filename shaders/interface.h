// The contract between the C++ host and every vkrot compute shader: binding numbers,
// specialization-constant ids, the call header and each kernel's parameter struct. Included by GLSL (through
// GL_GOOGLE_include_directive) and by C++ (src/gpu/kernel.hpp), which static_asserts the
// layout, so the two sides cannot drift.
#ifndef VKROT_SHADERS_INTERFACE_H
#define VKROT_SHADERS_INTERFACE_H

#ifdef __cplusplus
#include <cstdint>
namespace vkrot::iface {
using uint = std::uint32_t;
struct vec3 {
  float x, y, z;
};
struct vec4 {
  float x, y, z, w;
};
#define VKROT_CONST constexpr
#else
#define VKROT_CONST const
#endif

// Storage-buffer bindings of descriptor set 0. Every kernel writes binding kBindingOut; kernels
// that read a separate input take it from kBindingIn0 (and kBindingIn1, kBindingIn2). In-place
// calls bind the same buffer range as input and output.
VKROT_CONST uint kBindingOut = 0;
VKROT_CONST uint kBindingIn0 = 1;
VKROT_CONST uint kBindingIn1 = 2;
VKROT_CONST uint kBindingIn2 = 3;
VKROT_CONST uint kMaxBindings = 4;
// The CPU-device variants (*_cpu.comp) also read inputs in0, in1, in2 through RGBA32F uniform
// texel buffers over the same ranges (vectorised fetches on llvmpipe; see cpu_kernel.glsl).
VKROT_CONST uint kBindingTexelIn0 = 4;
VKROT_CONST uint kBindingTexelIn1 = 5;
VKROT_CONST uint kBindingTexelIn2 = 6;

// Specialization constants.
VKROT_CONST uint kSpecWorkgroupSize = 0;  // local_size_x
VKROT_CONST uint kSpecPointStride = 1;    // floats per point: 3 (packed xyz) or 4 (xyzw)
VKROT_CONST uint kSpecPointsPerInvocation = 2;  // *_cpu variants: consecutive elements per invocation

VKROT_CONST uint kDefaultWorkgroupSize = 64;

// Multi-call variants (<kernel>_multi, compiled with VKROT_MULTI_CALL): many small calls in one
// dispatch. Each call's header and parameters come from a table at kBindingCalls (one record
// per call: CallHeader, then the kernel's parameter struct, std430), and kBindingGroupCalls
// holds, per workgroup, the index of the call it works for.
VKROT_CONST uint kBindingCalls = 7;
VKROT_CONST uint kBindingGroupCalls = 8;

// Header flag bits.
VKROT_CONST uint kFlagSlerpShortest = 1u;  // slerp_each: flip q1 when dot(q0, q1) < 0
VKROT_CONST uint kFlagRotateOnly = 2u;     // deskew, deskew_keyframes: R only, no translation (normals)

// The first 16 bytes of every kernel's push-constant block (and of every multi-call record).
// A call works on elements [base, end) of its bindings; invocations past `end` do nothing.
struct CallHeader {
  uint end;        // one past the call's last element (single calls: the element count)
  uint flags;      // kFlag* bits the kernel reads
  uint base;       // multi-call: the call's first element in the packed buffers; else 0
  uint baseGroup;  // multi-call: the call's first workgroup; else 0
};

// Each kernel's parameters, after the header (kernels not listed take none): shared by GLSL
// (the kernel names its struct in KERNEL_PARAMS before including kernel_common.glsl) and C++
// (src/gpu/kernel.hpp ties each KernelId to its struct and static_asserts the layouts). Values
// are prepared in double on the host and rounded to float (src/engine/uniforms.hpp).

// rotate_quat: the unit quaternion (x, y, z, w).
struct RotateQuatParams {
  vec4 q;
};
// rotate_axis_angle: Rodrigues with a unit axis; oneMinusCos = 2 sin^2(angle/2).
struct RotateAxisAngleParams {
  vec3 axis;
  float cosAngle;
  float sinAngle;
  float oneMinusCos;
  float unused0;
  float unused1;
};
// slerp_arc (and deskew's rotation): unit endpoints a, b (b flipped for the shortest path where
// asked), the arc angle omega and sinc(omega).
struct SlerpArcParams {
  vec4 a;
  vec4 b;
  float omega;
  float sincOmega;
  float unused0;
  float unused1;
};
// compose_right: the right-hand factor of out[i] = a[i] b.
struct ComposeRightParams {
  vec4 b;
};
// transform_rigid: p' = q p q^-1 + t.
struct TransformRigidParams {
  vec4 q;
  vec3 t;
  float unused0;
};
// deskew: R(tau) = slerp along `arc`, t(tau) = t0 + tau dt.
struct DeskewParams {
  SlerpArcParams arc;
  vec3 t0;
  float unused0;
  vec3 dt;
  float unused1;
};

// ---- Rotation maths: batched conversions and element-wise operations (convert_rotation,
// quat_pair). Rotation formats, as floats per element in the buffers (float[] addressing):
VKROT_CONST uint kRotQuatXyzw = 0u;   // 4: x, y, z, w
VKROT_CONST uint kRotQuatWxyz = 1u;   // 4: w, x, y, z
VKROT_CONST uint kRotMatrix = 2u;     // 9: row-major 3x3
VKROT_CONST uint kRotRotVec = 3u;     // 3: axis * angle
VKROT_CONST uint kRotAxisAngle = 4u;  // 4: unit axis xyz, angle
VKROT_CONST uint kRotEuler = 5u;      // 3: angles in the sequence's order
VKROT_CONST uint kRotGimbalFlag = 6u; // output only: one uint per element, 1 at gimbal lock
// ConvertParams.options bits.
VKROT_CONST uint kConvDegreesIn = 1u;   // input angles (axis-angle, Euler) in degrees
VKROT_CONST uint kConvDegreesOut = 2u;  // output angles in degrees
VKROT_CONST uint kConvConjugate = 4u;   // conjugate the rotation (quaternion out, norm kept)
VKROT_CONST uint kConvInverse = 8u;     // q^-1 = conj(q) / |q|^2 (quaternion out, not normalised)
// quat_pair operations (PairParams.op).
VKROT_CONST uint kPairAngleBetween = 0u;     // in0, in1: quaternions xyzw; out: float radians
VKROT_CONST uint kPairRotationBetween = 1u;  // in0, in1: vec3 (3 floats); out: quaternion xyzw

// convert_rotation: out[i] = the rotation in0[i] (format `from`) written in format `to`.
// axes: Euler axes a0 | a1 << 4 | a2 << 8 (0 = x, 1 = y, 2 = z), | 1 << 12 when intrinsic.
struct ConvertParams {
  uint from;
  uint to;
  uint axes;
  uint options;
};
// quat_pair: out[i] = op(in0[i], in1[i]).
struct PairParams {
  uint op;
  uint unused0;
  uint unused1;
  uint unused2;
};

// Reductions (mean rotation, alignment). A reduction's "element" is a block of blockSize
// records; each invocation sums its block's terms in float with Kahan compensation (precise)
// and writes one partial record; the host adds the partials and the tail (count mod blockSize)
// in double. Records whose terms are not finite, or whose quaternion is zero, or whose weight
// is negative are left out of the sums and counted (the host then names the first one).
VKROT_CONST uint kFlagReduceWeighted = 256u;  // reduce_*: weights in the last input binding
// reduce_mean partial (floats): the 10 entries of sum w q q^T / |q|^2 in the order xx, xy, xz,
// xw, yy, yz, yw, zz, zw, ww; then sum w; then the count of records left out.
VKROT_CONST uint kReduceMeanPartialFloats = 12;
// reduce_pairs partial (floats), a' = a - offsetA and b' = b - offsetB: sum w; sum w a' (3);
// sum w b' (3); sum w |a'|^2; sum w a'_r b'_c (9, row-major in r); sum w |b'|^2; records left
// out; 0.
VKROT_CONST uint kReducePairsPartialFloats = 20;
// reduce_mean: in0 quaternions (xyzw), in1 weights (float; read when kFlagReduceWeighted).
struct ReduceMeanParams {
  uint blockSize;
  uint unused0;
  uint unused1;
  uint unused2;
};
// reduce_pairs: in0 points a, in1 points b (POINT_STRIDE floats each), in2 weights (float; read
// when kFlagReduceWeighted); a and b are shifted by the offsets (a point of each set, for
// centred sums without cancellation far from the origin) before their terms are formed.
struct ReducePairsParams {
  vec3 offsetA;
  uint blockSize;
  vec3 offsetB;
  float unused0;
};

// --- Interpolation along a trajectory (shaders/quat_trajectory.glsl).
// keyframe_slerp and deskew_keyframes: the keyframe table (ref::KeyframeTable's layout,
// reference_trajectory.hpp) is bound as in1; it starts at float index head.base * tableStride of that binding (the engine
// binds it as the leading bytes of a per-element array of tableStride floats per element, so
// that every call of a multi-call batch finds its own copy at its own first element).
struct KeyframeSlerpParams {
  uint keyCount;     // keyframes K >= 2
  uint tableStride;  // floats per element of the table binding
  uint unused0;
  uint unused1;
};

// --- Smooth interpolation (shaders/quat_spline.glsl): rotation_spline and squad_keyframes take
// KeyframeSlerpParams and their tables as keyframe_slerp does. rotation_spline's output by flag:
VKROT_CONST uint kFlagSplineVelocity = 4u;      // the angular velocity (3 floats per query)
VKROT_CONST uint kFlagSplineAcceleration = 8u;  // the angular acceleration (3 floats); neither: the rotation
// deskew_keyframes: the table's segments are the spline's (ref::makeSplinePoseTable) and R(t) is
// the rotation spline's (quat_spline.glsl) instead of the keyframe slerp.
VKROT_CONST uint kFlagDeskewSpline = 16u;

#ifdef __cplusplus
}  // namespace vkrot::iface
#endif
#undef VKROT_CONST

#endif  // VKROT_SHADERS_INTERFACE_H
