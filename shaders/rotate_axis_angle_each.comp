#version 450
// Rodrigues rotation of point i by axis-angle i = (axis x, y, z, angle in radians); the axis may
// have any length. Binding in0: points; in1: axis-angles; out: rotated points.
#extension GL_GOOGLE_include_directive : require
#include "kernel_common.glsl"

layout(std430, binding = kBindingIn0) readonly buffer In { float src[]; };
layout(std430, binding = kBindingIn1) readonly buffer AxisAngles { vec4 axis_angles[]; };
layout(std430, binding = kBindingOut) writeonly buffer Out { float dst[]; };

void main() {
  uint end = pc.head.end;
  uint i = element_index();
  if (i >= end) return;
  uint b = i * POINT_STRIDE;
  vec4 aa = axis_angles[i];
  vec3 p = rodrigues_rotate_axis_angle(aa.xyz, aa.w, vec3(src[b], src[b + 1], src[b + 2]));
  dst[b] = p.x;
  dst[b + 1] = p.y;
  dst[b + 2] = p.z;
  if (POINT_STRIDE == 4) dst[b + 3] = src[b + 3];
}
