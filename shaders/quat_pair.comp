#version 450
// Element-wise operations on pairs: out[i] = op(in0[i], in1[i]) (interface.h's kPair*):
// the angle between quaternions a[i], b[i] (float radians out), or the rotation taking
// direction u[i] to v[i] (vec3 in as 3 floats, quaternion xyzw out). quat_convert.glsl has the
// formulas and bounds.
#extension GL_GOOGLE_include_directive : require
#define KERNEL_PARAMS PairParams
#include "kernel_common.glsl"
#include "quat_convert.glsl"

layout(std430, binding = kBindingIn0) readonly buffer A { float a[]; };
layout(std430, binding = kBindingIn1) readonly buffer B { float b[]; };
layout(std430, binding = kBindingOut) writeonly buffer Out { float dst[]; };

void main() {
  uint end = pc.head.end;
  uint op = pc.params.op;
  uint i = element_index();
  if (i >= end) return;
  if (op == kPairAngleBetween) {
    uint k = 4u * i;
    dst[i] = qc_angle_between(vec4(a[k], a[k + 1u], a[k + 2u], a[k + 3u]),
                              vec4(b[k], b[k + 1u], b[k + 2u], b[k + 3u]));
  } else {
    uint k = 3u * i;
    vec4 q = qc_rotation_between(vec3(a[k], a[k + 1u], a[k + 2u]), vec3(b[k], b[k + 1u], b[k + 2u]));
    uint o = 4u * i;
    dst[o] = q.x; dst[o + 1u] = q.y; dst[o + 2u] = q.z; dst[o + 3u] = q.w;
  }
}
