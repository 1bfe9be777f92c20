#version 450
// Rigid transform of every point by one pose: p' = R p + t, R a unit quaternion (normalised in
// double on the host) and t a translation, both rounded to float on the host.
// pc.p0 = q (x, y, z, w); pc.p1.xyz = t. Binding in0: points; out: transformed points (may be the
// same buffer). Error <= 8 eps |p| + eps |t| against R p + t of the double pose.
#extension GL_GOOGLE_include_directive : require
#include "kernel_common.glsl"

layout(std430, binding = kBindingIn0) readonly buffer In { float src[]; };
layout(std430, binding = kBindingOut) writeonly buffer Out { float dst[]; };

void main() {
  uint count = pc.count;
  vec4 q = pc.p0;
  vec3 t = pc.p1.xyz;
  uint i = element_index();
  if (i >= count) return;
  uint b = i * POINT_STRIDE;
  vec3 p = quat_rotate_unit(q, vec3(src[b], src[b + 1], src[b + 2])) + t;
  dst[b] = p.x;
  dst[b + 1] = p.y;
  dst[b + 2] = p.z;
  if (POINT_STRIDE == 4) dst[b + 3] = src[b + 3];
}
