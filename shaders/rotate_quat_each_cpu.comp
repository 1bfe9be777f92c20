#version 450
// rotate_quat_each.comp for CPU devices (llvmpipe): see cpu_point_kernel.glsl. Point i is rotated
// by quaternion i (any non-zero length). Texel in0: points; texel in1:
// quaternions (x, y, z, w); out: rotated points.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#include "kernel_common.glsl"

layout(binding = kBindingTexelIn1) uniform samplerBuffer quatTexels;

void kernel_uniforms() {}
vec3 kernel_point(vec3 p, uint i) { return quat_rotate(texelFetch(quatTexels, int(i)), p); }

#include "cpu_point_kernel.glsl"
