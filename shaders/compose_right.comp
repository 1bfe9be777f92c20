#version 450
// Composition with one right-hand factor: out[i] = a[i]·b. pc.p0 = b.
// Binding in0: a; out: products (may be a's buffer).
#extension GL_GOOGLE_include_directive : require
#include "kernel_common.glsl"

layout(std430, binding = kBindingIn0) readonly buffer A { vec4 a[]; };
layout(std430, binding = kBindingOut) writeonly buffer Out { vec4 dst[]; };

void main() {
  uint count = pc.count;
  vec4 b = pc.p0;
  uint i = element_index();
  if (i >= count) return;
  dst[i] = quat_mul(a[i], b);
}
