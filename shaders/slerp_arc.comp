#version 450
// Slerp along one arc at many t: out[i] = quat_slerp_arc(..., t[i]) = normalize(w0 a + w1 b) with
// the arc set up in double on the host. pc.params: SlerpArcParams (unit a,
// b already flipped for the shortest path, Omega, sinc(Omega)). Binding in0: t (float); out: results.
#extension GL_GOOGLE_include_directive : require
#define KERNEL_PARAMS SlerpArcParams
#include "kernel_common.glsl"

layout(std430, binding = kBindingIn0) readonly buffer T { float ts[]; };
layout(std430, binding = kBindingOut) writeonly buffer Out { vec4 dst[]; };

void main() {
  uint end = pc.head.end;
  vec4 a = pc.params.a;
  vec4 b = pc.params.b;
  float omega = pc.params.omega;
  float sinc_omega = pc.params.sincOmega;
  uint i = element_index();
  if (i >= end) return;
  dst[i] = quat_slerp_arc(a, b, omega, sinc_omega, ts[i]);
}
