// The contract between the C++ host and every vkrot compute shader: binding numbers,
// specialization-constant ids and the push-constant block. Included by GLSL (through
// GL_GOOGLE_include_directive) and by C++ (src/gpu/kernel.hpp), which static_asserts the
// layout, so the two sides cannot drift.
#ifndef VKROT_SHADERS_INTERFACE_H
#define VKROT_SHADERS_INTERFACE_H

#ifdef __cplusplus
#include <cstdint>
namespace vkrot::iface {
using uint = std::uint32_t;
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

// Push-constant flag bits.
VKROT_CONST uint kFlagSlerpShortest = 1u;  // slerp: flip q1 when dot(q0, q1) < 0
VKROT_CONST uint kFlagRotateOnly = 2u;     // deskew: apply R(tau) only, no translation (normals)

// One push-constant block for all kernels (96 bytes, within the 128 every device offers).
// What p0..p4 hold depends on the kernel; see each .comp file (unused ones are zero).
#ifdef __cplusplus
struct PushConstants {
#else
layout(push_constant, std430) uniform PushConstants {
#endif
  vec4 p0;
  vec4 p1;
  vec4 p2;
  vec4 p3;
  vec4 p4;
  uint count;  // elements in this dispatch; invocations with index >= count do nothing
  uint flags;
  uint reserved0;
  uint reserved1;
#ifdef __cplusplus
};
#else
} pc;
#endif

#ifdef __cplusplus
}  // namespace vkrot::iface
#endif
#undef VKROT_CONST

#endif  // VKROT_SHADERS_INTERFACE_H
