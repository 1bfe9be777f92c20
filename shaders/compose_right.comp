#version 450
// Composition with one right-hand factor: out[i] = a[i]·b. pc.params.b = b.
// Binding in0: a; out: products (may be a's buffer).
#extension GL_GOOGLE_include_directive : require
#define KERNEL_PARAMS ComposeRightParams
#include "kernel_common.glsl"

layout(std430, binding = kBindingIn0) readonly buffer A { vec4 a[]; };
layout(std430, binding = kBindingOut) writeonly buffer Out { vec4 dst[]; };

void main() {
  uint end = pc.head.end;
  vec4 b = pc.params.b;
  uint i = element_index();
  if (i >= end) return;
  dst[i] = quat_mul(a[i], b);
}
