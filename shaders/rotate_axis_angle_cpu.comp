#version 450
// rotate_axis_angle.comp for CPU devices (llvmpipe): see cpu_point_kernel.glsl.
// pc.params: RotateAxisAngleParams (unit axis, cos, sin, 1 - cos).
// Texel in0: points; out: rotated points (may be the same memory).
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#define KERNEL_PARAMS RotateAxisAngleParams
#include "kernel_common.glsl"

vec3 g_k;
float g_c, g_s, g_omc;

void kernel_uniforms() {
  g_k = pc.params.axis;
  g_c = pc.params.cosAngle;
  g_s = pc.params.sinAngle;
  g_omc = pc.params.oneMinusCos;
}
vec3 kernel_point(vec3 p, uint i) { return rodrigues_rotate(g_k, g_c, g_s, g_omc, p); }

#include "cpu_point_kernel.glsl"
