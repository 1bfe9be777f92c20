#version 450
// Rodrigues rotation of every point about one axis by one angle, with the trigonometry done in
// double on the host. pc.p0 = (unit axis k, cos angle); pc.p1.xy = (sin angle, 2 sin^2(angle/2)).
// Binding in0: points; out: rotated points.
#extension GL_GOOGLE_include_directive : require
#include "kernel_common.glsl"

layout(std430, binding = kBindingIn0) readonly buffer In { float src[]; };
layout(std430, binding = kBindingOut) writeonly buffer Out { float dst[]; };

void main() {
  uint count = pc.count;
  vec3 k = pc.p0.xyz;
  float c = pc.p0.w;
  float s = pc.p1.x;
  float omc = pc.p1.y;
  uint i = element_index();
  if (i >= count) return;
  uint b = i * POINT_STRIDE;
  vec3 p = rodrigues_rotate(k, c, s, omc, vec3(src[b], src[b + 1], src[b + 2]));
  dst[b] = p.x;
  dst[b + 1] = p.y;
  dst[b + 2] = p.z;
  if (POINT_STRIDE == 4) dst[b + 3] = src[b + 3];
}
