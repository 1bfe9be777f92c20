#version 450
// Element-wise composition: out[i] = a[i]·b[i] (b[i] first, then a[i]); not renormalised.
// Binding in0: a; in1: b; out: products (may be a's or b's buffer).
#extension GL_GOOGLE_include_directive : require
#include "kernel_common.glsl"

layout(std430, binding = kBindingIn0) readonly buffer A { vec4 a[]; };
layout(std430, binding = kBindingIn1) readonly buffer B { vec4 b[]; };
layout(std430, binding = kBindingOut) writeonly buffer Out { vec4 dst[]; };

void main() {
  uint end = pc.head.end;
  uint i = element_index();
  if (i >= end) return;
  dst[i] = quat_mul(a[i], b[i]);
}
