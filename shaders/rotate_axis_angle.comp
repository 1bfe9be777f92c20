#version 450
// Rodrigues rotation of every point about one axis by one angle, with the trigonometry done in
// double on the host. pc.params: RotateAxisAngleParams.
// Binding in0: points; out: rotated points.
#extension GL_GOOGLE_include_directive : require
#define KERNEL_PARAMS RotateAxisAngleParams
#include "kernel_common.glsl"

layout(std430, binding = kBindingIn0) readonly buffer In { float src[]; };
layout(std430, binding = kBindingOut) writeonly buffer Out { float dst[]; };

void main() {
  uint end = pc.head.end;
  vec3 k = pc.params.axis;
  float c = pc.params.cosAngle;
  float s = pc.params.sinAngle;
  float omc = pc.params.oneMinusCos;
  uint i = element_index();
  if (i >= end) return;
  uint b = i * POINT_STRIDE;
  vec3 p = rodrigues_rotate(k, c, s, omc, vec3(src[b], src[b + 1], src[b + 2]));
  dst[b] = p.x;
  dst[b + 1] = p.y;
  dst[b + 2] = p.z;
  if (POINT_STRIDE == 4) dst[b + 3] = src[b + 3];
}
