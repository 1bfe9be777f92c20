#version 450
// Rigid transform of every point by one pose: p' = R p + t, R a unit quaternion (normalised in
// double on the host) and t a translation, both rounded to float on the host.
// pc.params.q = q (x, y, z, w); pc.params.t = t. Binding in0: points; out: transformed points (may be the
// same buffer). Error <= 8 eps |p| + eps |t| against R p + t of the double pose.
#extension GL_GOOGLE_include_directive : require
#define KERNEL_PARAMS TransformRigidParams
#include "kernel_common.glsl"

layout(std430, binding = kBindingIn0) readonly buffer In { float src[]; };
layout(std430, binding = kBindingOut) writeonly buffer Out { float dst[]; };

void main() {
  uint end = pc.head.end;
  vec4 q = pc.params.q;
  vec3 t = pc.params.t;
  uint i = element_index();
  if (i >= end) return;
  uint b = i * POINT_STRIDE;
  vec3 p = quat_rotate_unit(q, vec3(src[b], src[b + 1], src[b + 2])) + t;
  dst[b] = p.x;
  dst[b + 1] = p.y;
  dst[b + 2] = p.z;
  if (POINT_STRIDE == 4) dst[b + 3] = src[b + 3];
}
