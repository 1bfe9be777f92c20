#version 450
// rotate_axis_angle.comp for CPU devices (llvmpipe): see cpu_point_kernel.glsl.
// pc.p0 = (unit axis k, cos angle); pc.p1.xy = (sin angle, 2 sin^2(angle/2)).
// Texel in0: points; out: rotated points (may be the same memory).
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#include "kernel_common.glsl"

vec3 g_k;
float g_c, g_s, g_omc;

void kernel_uniforms() {
  g_k = pc.p0.xyz;
  g_c = pc.p0.w;
  g_s = pc.p1.x;
  g_omc = pc.p1.y;
}
vec3 kernel_point(vec3 p, uint i) { return rodrigues_rotate(g_k, g_c, g_s, g_omc, p); }

#include "cpu_point_kernel.glsl"
