#version 450
// Rotate point i by quaternion i (any non-zero length; rotation by q/|q|, no square root).
// Binding in0: points; in1: quaternions (x, y, z, w); out: rotated points.
#extension GL_GOOGLE_include_directive : require
#include "kernel_common.glsl"

layout(std430, binding = kBindingIn0) readonly buffer In { float src[]; };
layout(std430, binding = kBindingIn1) readonly buffer Quats { vec4 quats[]; };
layout(std430, binding = kBindingOut) writeonly buffer Out { float dst[]; };

void main() {
  uint end = pc.head.end;
  uint i = element_index();
  if (i >= end) return;
  uint b = i * POINT_STRIDE;
  vec3 p = quat_rotate(quats[i], vec3(src[b], src[b + 1], src[b + 2]));
  dst[b] = p.x;
  dst[b + 1] = p.y;
  dst[b + 2] = p.z;
  if (POINT_STRIDE == 4) dst[b + 3] = src[b + 3];
}
