#version 450
// rotate_axis_angle_each.comp for CPU devices (llvmpipe): see cpu_point_kernel.glsl. Point i is
// rotated by axis-angle i = (axis x, y, z, angle in radians). Texel in0: points;
// texel in1: axis-angles; out: rotated points.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#include "kernel_common.glsl"

layout(binding = kBindingTexelIn1) uniform samplerBuffer axisAngleTexels;

void kernel_uniforms() {}
vec3 kernel_point(vec3 p, uint i) {
  const vec4 aa = texelFetch(axisAngleTexels, int(i));
  return rodrigues_rotate_axis_angle(aa.xyz, aa.w, p);
}

#include "cpu_point_kernel.glsl"
