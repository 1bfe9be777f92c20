#version 450
// Slerp along one arc at many t: out[i] = quat_slerp_arc(..., t[i]) = normalize(w0 a + w1 b) with
// the arc set up in double on the host. pc.p0 = a, pc.p1 = b (unit, b already flipped for the
// shortest path), pc.p2.xy = (Omega, sinc(Omega)). Binding in0: t (float); out: results.
#extension GL_GOOGLE_include_directive : require
#include "kernel_common.glsl"

layout(std430, binding = kBindingIn0) readonly buffer T { float ts[]; };
layout(std430, binding = kBindingOut) writeonly buffer Out { vec4 dst[]; };

void main() {
  uint count = pc.count;
  vec4 a = pc.p0;
  vec4 b = pc.p1;
  float omega = pc.p2.x;
  float sinc_omega = pc.p2.y;
  uint i = element_index();
  if (i >= count) return;
  dst[i] = quat_slerp_arc(a, b, omega, sinc_omega, ts[i]);
}
