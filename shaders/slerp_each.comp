#version 450
// Element-wise slerp: out[i] = slerp(q0[i], q1[i], t[i]); shortest path when
// pc.head.flags & kFlagSlerpShortest. Binding in0: q0; in1: q1; in2: t (float); out: results.
#extension GL_GOOGLE_include_directive : require
#include "kernel_common.glsl"

layout(std430, binding = kBindingIn0) readonly buffer Q0 { vec4 q0[]; };
layout(std430, binding = kBindingIn1) readonly buffer Q1 { vec4 q1[]; };
layout(std430, binding = kBindingIn2) readonly buffer T { float ts[]; };
layout(std430, binding = kBindingOut) writeonly buffer Out { vec4 dst[]; };

void main() {
  uint end = pc.head.end;
  bool shortest = (pc.head.flags & kFlagSlerpShortest) != 0u;
  uint i = element_index();
  if (i >= end) return;
  dst[i] = quat_slerp(q0[i], q1[i], ts[i], shortest);
}
