#version 450
// Per-point pose interpolation (LiDAR de-skew): point i gets p' = R(tau_i) p + t(tau_i), with
// R(tau) = slerp from the start rotation (tau = 0) to the end rotation (tau = 1) along an arc set
// up once in double on the host (as slerp_arc.comp: the same quaternion), and
// t(tau) = t0 + tau dt, dt = t1 - t0 computed in double on the host. tau outside [0, 1]
// extrapolates. With pc.head.flags & kFlagRotateOnly only R(tau) is applied (normals,
// directions). pc.params: DeskewParams (interface.h).
// Binding in0: points; in1: tau (float, one per point); out: transformed points (may be in0).
#extension GL_GOOGLE_include_directive : require
#define KERNEL_PARAMS DeskewParams
#include "kernel_common.glsl"

layout(std430, binding = kBindingIn0) readonly buffer In { float src[]; };
layout(std430, binding = kBindingIn1) readonly buffer Tau { float taus[]; };
layout(std430, binding = kBindingOut) writeonly buffer Out { float dst[]; };

void main() {
  uint end = pc.head.end;
  vec4 a = pc.params.arc.a;
  vec4 b = pc.params.arc.b;
  float omega = pc.params.arc.omega;
  float sinc_omega = pc.params.arc.sincOmega;
  vec3 t0 = pc.params.t0;
  vec3 dt = pc.params.dt;
  bool rotate_only = (pc.head.flags & kFlagRotateOnly) != 0u;
  uint i = element_index();
  if (i >= end) return;
  uint base = i * POINT_STRIDE;
  float tau = taus[i];
  vec3 p = quat_rotate_unit(quat_slerp_arc(a, b, omega, sinc_omega, tau),
                            vec3(src[base], src[base + 1], src[base + 2]));
  if (!rotate_only) p = p + (t0 + tau * dt);
  dst[base] = p.x;
  dst[base + 1] = p.y;
  dst[base + 2] = p.z;
  if (POINT_STRIDE == 4) dst[base + 3] = src[base + 3];
}
