#version 450
// Rotate every point by one unit quaternion (normalised in double on the host).
// pc.params.q = q (x, y, z, w). Binding in0: points; out: rotated points (may be the same buffer).
#extension GL_GOOGLE_include_directive : require
#define KERNEL_PARAMS RotateQuatParams
#include "kernel_common.glsl"

layout(std430, binding = kBindingIn0) readonly buffer In { float src[]; };
layout(std430, binding = kBindingOut) writeonly buffer Out { float dst[]; };

void main() {
  uint end = pc.head.end;
  vec4 q = pc.params.q;
  uint i = element_index();
  if (i >= end) return;
  uint b = i * POINT_STRIDE;
  vec3 p = quat_rotate_unit(q, vec3(src[b], src[b + 1], src[b + 2]));
  dst[b] = p.x;
  dst[b + 1] = p.y;
  dst[b + 2] = p.z;
  if (POINT_STRIDE == 4) dst[b + 3] = src[b + 3];
}
