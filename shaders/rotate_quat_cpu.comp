#version 450
// rotate_quat.comp for CPU devices (llvmpipe): see cpu_point_kernel.glsl. pc.params.q = q (x, y, z, w),
// unit length. Texel in0: points; out: rotated points (may be the same memory).
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#define KERNEL_PARAMS RotateQuatParams
#include "kernel_common.glsl"

vec4 g_q;

void kernel_uniforms() { g_q = pc.params.q; }
vec3 kernel_point(vec3 p, uint i) { return quat_rotate_unit(g_q, p); }

#include "cpu_point_kernel.glsl"
